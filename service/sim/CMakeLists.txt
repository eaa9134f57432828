# cubed_sim: the cube simulator (plant, sensor model with independent die clocks, scenarios),
# a lsm9ds0::SampleSource for the fake chip; cube-sim: offline raw-log and truth generator.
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
)
target_include_directories(cubed_sim PUBLIC ${PROJECT_SOURCE_DIR}/service)
# commanded_plant: the command and motor channels, and its helper thread.
target_link_libraries(cubed_sim PUBLIC cubed::shm cubed_logfmt Threads::Threads)

add_executable(cube-sim cube_sim_main.cpp)
target_link_libraries(cube-sim PRIVATE cubed_sim cubed_config cubed_logfmt cubed_cli fmt::fmt)
install(TARGETS cube-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
cubed_add_manpage(cube-sim "simulate the balancing cube and write raw IMU logs")
