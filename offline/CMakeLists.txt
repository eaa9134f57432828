# cubed_offline: what runs beside the service, never in it (it allocates, throws, reads whole
# files): one raw sample → estimate + status through the service loop's own path (pipeline/),
# a whole raw log → estimate log (cube-replay, make accuracy), the fused filter's frequency
# response, the project's one least-squares fit (cubecal's calibration lines, cubeid's
# dynamics), and the one static-pose calibration fit (pose_stats → pose_fit, with face_fit for
# the z axes) that cubecal gives operators and make accuracy measures. cube-replay: the
# command-line tool.
add_library(cubed_offline STATIC
  replay_sample.cpp
  replay_log.cpp
  fused_group_delay.cpp
  least_squares.cpp
  pose_stats.cpp
  face_fit.cpp
  pose_fit.cpp
)
target_include_directories(cubed_offline PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/service)
target_link_libraries(cubed_offline PUBLIC cubed_pipeline cubed_estimator cubed_logfmt Eigen3::Eigen PRIVATE fmt::fmt)

add_executable(cube-replay cube_replay_main.cpp)
target_link_libraries(cube-replay PRIVATE cubed_offline cubed_config cubed_cli cubed_recording_input fmt::fmt)
install(TARGETS cube-replay RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
cubed_add_manpage(cube-replay "run the cubed estimator offline over a raw IMU log")
