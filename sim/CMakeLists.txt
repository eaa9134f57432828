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
)
# "sim/..." from the project's root, the service's headers (hw/, lsm9ds0/) as the service has them.
target_include_directories(cubed_sim PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/service)
# commanded_plant: the command and motor channels, and its helper thread; the fake bus models
# the Pi's I²C controller (cubed_hw) and answers with the register map (lsm9ds0/, headers).
target_link_libraries(cubed_sim PUBLIC cubed::shm cubed_logfmt cubed_hw Threads::Threads)

add_executable(cube-sim cube_sim_main.cpp)
target_link_libraries(cube-sim PRIVATE cubed_sim cubed_config cubed_logfmt cubed_cli fmt::fmt)
install(TARGETS cube-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
cubed_add_manpage(cube-sim "simulate the balancing cube and write raw IMU logs")
