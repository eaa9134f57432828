# The glue between the stages of the data flow (driver decode → estimator → publish), shared by
# the service loop and the offline replay so both run the same path.
add_library(cubed_pipeline STATIC drive_input.cpp estimator_input.cpp state_status.cpp)
target_include_directories(cubed_pipeline PUBLIC ${PROJECT_SOURCE_DIR}/service)
target_link_libraries(cubed_pipeline PUBLIC cubed_lsm9ds0 cubed_estimator cubed::shm)
