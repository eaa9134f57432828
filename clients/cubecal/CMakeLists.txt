# cubecal: the commissioning report's calibration (docs/physics.md §7) as a tool — `record` a
# pose from the service's ring, `fit` the poses (and a motion recording) into the config's
# [calibration.*] sections.
# cubecal_core is the library the tests call. The static-pose and face fits and the least
# squares are cubed_offline's (offline/pose_fit.hpp), which make accuracy runs too.
add_library(cubecal_core STATIC
  raw_samples.cpp
  gyro_motion_fit.cpp
  angle_error.cpp
  calibration_toml.cpp
  svg_figure.cpp
  fit_report.cpp
  fit_command.cpp
  stillness.cpp
  record_command.cpp
)
target_include_directories(cubecal_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/service)
target_link_libraries(cubecal_core PUBLIC cubed_offline cubed_pipeline cubed_estimator cubed_logfmt cubed_config cubed::shm
                                          Eigen3::Eigen fmt::fmt PRIVATE cubed_recording_input)

add_executable(cubecal main.cpp)
target_link_libraries(cubecal PRIVATE cubecal_core cubed_cli)
install(TARGETS cubecal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
cubed_add_manpage(cubecal "calibrate the cube's two LSM9DS0 IMUs")
