# The service: the loop and its wiring as a library (tests drive a Loop directly), and the
# `cubed` executable around it.
# No simulator in it: the simulated cube is a plug-in (simulation_plugin.hpp), found beside the
# executable in the build tree or in LIBDIR/cubed/ relative to BINDIR once installed.
cubed_service_library(cubed_service
  SOURCES loop.cpp hardware.cpp simulation_plugin.cpp
  PUBLIC cubed_pipeline cubed_lsm9ds0 cubed_hw cubed_gpiod cubed_estimator cubed_rt cubed_config cubed::shm
         PkgConfig::SYSTEMD Threads::Threads ${CMAKE_DL_LIBS})
file(RELATIVE_PATH cubed_sim_plugin_dir ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR}/cubed)
target_compile_definitions(cubed_service PRIVATE CUBED_SIM_PLUGIN_RELATIVE_DIR="${cubed_sim_plugin_dir}")

add_executable(cubed main.cpp)
target_link_libraries(cubed PRIVATE cubed_service cubed_cli fmt::fmt)
install(TARGETS cubed RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
cubed_add_manpage(cubed "real-time state estimation for the balancing cube")
