# cubed_config: cubed.toml read with toml++ and validated key by key (unit, range, type,
# unknown keys) into the components' parameter structs, before anything is opened.
add_library(cubed_config STATIC
  config_error.cpp
  config_file.cpp
  shm_names.cpp
  table_reader.cpp
  read_service.cpp
  read_lsm9ds0.cpp
  read_estimator.cpp
  read_sim.cpp
  config.cpp
)
target_include_directories(cubed_config PUBLIC ${PROJECT_SOURCE_DIR}/service)
# cubed_estimator for its check() of what spans keys, cubed_sim for SensorModelParams' defaults;
# lsm9ds0/ contributes headers only.
target_link_libraries(cubed_config PUBLIC tomlplusplus::tomlplusplus cubed_estimator cubed_sim cubed::shm PRIVATE fmt::fmt)
