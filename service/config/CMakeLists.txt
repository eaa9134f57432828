# cubed_config: cubed.toml read with toml++ and validated key by key (unit, range, type,
# unknown keys) into the components' parameter structs, before anything is opened.
# cubed_config_files: reading a TOML file safely and layering its drop-ins (config_layers.hpp),
# without the components: cubestat links it to find [shm] name the way the service does.
cubed_service_library(cubed_config_files
  SOURCES config_error.cpp config_file.cpp config_layers.cpp dropin_writer.cpp
  PUBLIC tomlplusplus::tomlplusplus)

# cubed_estimator for its check() of what spans keys; lsm9ds0/ contributes headers only. The
# simulator's [sim] tables are read by cubed_sim (sim/sim_config.hpp), which links this.
cubed_service_library(cubed_config
  SOURCES shm_names.cpp table_reader.cpp read_service.cpp read_lsm9ds0.cpp read_estimator.cpp config.cpp
  PUBLIC cubed_config_files tomlplusplus::tomlplusplus cubed_estimator cubed::shm
  PRIVATE fmt::fmt)
