# cubed_logfmt: the raw-log, estimate and truth CSV formats (writers and streaming readers).
add_library(cubed_logfmt STATIC
  csv_row.cpp
  drive_columns.cpp
  raw_log.cpp
  state_log.cpp
)
target_include_directories(cubed_logfmt PUBLIC ${PROJECT_SOURCE_DIR}/service)
target_link_libraries(cubed_logfmt PUBLIC fmt::fmt)
