# cubed_sim: the cube simulator (plant, sensor model with independent die clocks, scenarios)
# and the register-level fake LSM9DS0 bus it feeds; cube-sim: offline raw-log and truth
# generator. Not linked into the production cubed (see the hardware plug-in below).
add_library(cubed_sim STATIC
  plant.cpp
  die_clock.cpp
  sensor_model_params.cpp
  sensor_model.cpp
  state_history.cpp
  balance_law.cpp
  scenario.cpp
  motion_scenarios.cpp
  face_pose.cpp
  cube_sim.cpp
  commanded_plant.cpp
  raw_sampler.cpp
  fake_die.cpp
  fake_bus.cpp
  sim_config.cpp
)
# "sim/..." from the project's root, the service's headers (hw/, lsm9ds0/) as the service has them.
target_include_directories(cubed_sim PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/service)
# commanded_plant: the command and motor channels, and its helper thread; the fake bus models
# the Pi's I²C controller (cubed_hw) and answers with the register map (lsm9ds0/, headers).
target_link_libraries(cubed_sim PUBLIC cubed::shm cubed_logfmt cubed_hw cubed_config Threads::Threads)

# The simulated cube as the service's plug-in (service/loop/simulation_plugin.hpp). Beside
# cubed in the build tree, LIBDIR/cubed/ once installed. Its libraries' symbols stay inside it
# (--exclude-libs): only cubed_simulation_plugin() is exported.
add_library(cubed-sim-hardware MODULE hardware_plugin.cpp)
set_target_properties(cubed-sim-hardware PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/service/loop
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(cubed-sim-hardware PRIVATE ${PROJECT_SOURCE_DIR}/service)
target_link_libraries(cubed-sim-hardware PRIVATE cubed_sim cubed_config)
target_link_options(cubed-sim-hardware PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
add_dependencies(cubed cubed-sim-hardware)  # `ninja cubed` builds what its simulated cube needs
install(TARGETS cubed-sim-hardware LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/cubed)

add_executable(cube-sim cube_sim_main.cpp)
target_link_libraries(cube-sim PRIVATE cubed_sim cubed_config cubed_logfmt cubed_cli fmt::fmt)
install(TARGETS cube-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
cubed_add_manpage(cube-sim "simulate the balancing cube and write raw IMU logs")
