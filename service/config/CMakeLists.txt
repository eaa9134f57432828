# cubed_config: cubed.toml read with toml++ and validated key by key (unit, range, type,
# unknown keys) into the components' parameter structs, before anything is opened.
# cubed_config_files: the small TOML-reading library every loader shares, without the
# components: reading a file safely and layering its drop-ins (config_layers.hpp), and typed,
# range-checked reads that name file, line and key (table_reader.hpp). cubestat links it to
# find [shm] name the way the service does; the simulator's loader (sim/sim_config.hpp), the
# balancer's and the bridge's read their own tables with it.
cubed_service_library(cubed_config_files
  SOURCES config_error.cpp config_file.cpp config_layers.cpp dropin_writer.cpp table_reader.cpp
  PUBLIC tomlplusplus::tomlplusplus
  PRIVATE fmt::fmt)

# cubed_estimator for its check() of what spans keys; lsm9ds0/ contributes headers only. The
# simulator's [sim] tables are read by cubed_sim (sim/sim_config.hpp), which links this.
cubed_service_library(cubed_config
  SOURCES shm_names.cpp read_service.cpp read_lsm9ds0.cpp read_estimator.cpp config.cpp timing_advice.cpp
  PUBLIC cubed_config_files tomlplusplus::tomlplusplus cubed_estimator cubed::shm
  PRIVATE fmt::fmt)
