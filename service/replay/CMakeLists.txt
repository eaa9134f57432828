# cubed_replay: one raw sample → estimate + status through the service loop's own path
# (pipeline/), a whole raw log → estimate log, the fused filter's frequency response (it
# allocates: never in the service); cube-replay: the command-line tool. The static-pose
# calibration fit is cubecal's alone (clients/cubecal/pose_fit.hpp); make accuracy uses it.
add_library(cubed_replay STATIC replay_sample.cpp replay_log.cpp fused_group_delay.cpp)
target_include_directories(cubed_replay PUBLIC ${PROJECT_SOURCE_DIR}/service)
target_link_libraries(cubed_replay PUBLIC cubed_pipeline cubed_estimator cubed_logfmt)

add_executable(cube-replay cube_replay_main.cpp)
target_link_libraries(cube-replay PRIVATE cubed_replay cubed_config cubed_cli fmt::fmt)
install(TARGETS cube-replay RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
cubed_add_manpage(cube-replay "run the cubed estimator offline over a raw IMU log")
