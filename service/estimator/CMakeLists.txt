# cubed_estimator: phi, phi_dot, phi_ddot, theta from two LSM9DS0s. Pure computation on Eigen:
# no I/O, no allocation after construction, no exceptions in update().
add_library(cubed_estimator STATIC
  calibration.cpp
  params.cpp
  baseline_mode.cpp
  fused.cpp
  model_mode.cpp
  estimator.cpp
)
target_include_directories(cubed_estimator PUBLIC ${PROJECT_SOURCE_DIR}/service)
target_link_libraries(cubed_estimator PUBLIC Eigen3::Eigen)
