# The service: the loop and its wiring as a library (tests drive a Loop directly), and the
# `cubed` executable around it.
add_library(cubed_service STATIC loop.cpp hardware.cpp)
target_include_directories(cubed_service PUBLIC ${PROJECT_SOURCE_DIR}/service)
target_link_libraries(cubed_service PUBLIC cubed_pipeline cubed_lsm9ds0 cubed_hw cubed_gpiod cubed_estimator cubed_sim
                      cubed_rt cubed_config cubed::shm PkgConfig::SYSTEMD Threads::Threads)

add_executable(cubed main.cpp)
target_link_libraries(cubed PRIVATE cubed_service cubed_cli fmt::fmt)
install(TARGETS cubed RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
cubed_add_manpage(cubed "real-time state estimation for the balancing cube")
