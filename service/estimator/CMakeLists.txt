# cubed_estimator: phi, phi_dot, phi_ddot, theta from two LSM9DS0s. Pure computation on Eigen:
# no I/O, no allocation after construction, no exceptions in update().
cubed_service_library(cubed_estimator
  SOURCES calibration.cpp params.cpp measurement.cpp baseline_mode.cpp fused.cpp model_mode.cpp kalman_run.cpp
          modes.cpp estimator.cpp
  PUBLIC Eigen3::Eigen)
