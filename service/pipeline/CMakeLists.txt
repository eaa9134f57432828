# The glue between the stages of the data flow (driver decode → estimator → publish), shared by
# the service loop and the offline replay so both run the same path.
cubed_service_library(cubed_pipeline
  SOURCES drive_input.cpp estimator_input.cpp state_status.cpp
  PUBLIC cubed_lsm9ds0 cubed_estimator cubed::shm)
