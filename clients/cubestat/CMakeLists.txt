# cubestat: the operator's monitor of the state segment (vmstat-like lines, --once health
# check, --json, --hist, --watch, --record). Reads the segment only through cubed::shm, the
# same library an outside controller uses; --record writes logfmt's raw-log CSV format.
add_library(cubestat_core STATIC
  snapshot.cpp
  segment_discovery.cpp
  status_letters.cpp
  rate_window.cpp
  table.cpp
  json_report.cpp
  histogram_text.cpp
  sparkline.cpp
  terminal.cpp
  stop_signal.cpp
  watch.cpp
  table_mode.cpp
  options.cpp
  controller_view.cpp
  channel_table.cpp
  record_csv.cpp)
target_include_directories(cubestat_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cubestat_core PUBLIC cubed::shm cubed_logfmt fmt::fmt nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus cubed_config_files cubed_cli)

# --record: CSV, or MCAP on cube-bridge's topics (clients/topics, clients/mcap).
add_library(cubestat_record STATIC recorder.cpp mcap_recorder.cpp)
target_link_libraries(cubestat_record PUBLIC cubestat_core cube_topics cubed_mcap)

add_executable(cubestat main.cpp)
target_link_libraries(cubestat PRIVATE cubestat_core cubestat_record)
install(TARGETS cubestat RUNTIME)
cubed_add_manpage(cubestat "monitor the cubed state segment")
