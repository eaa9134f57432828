# cubed_logfmt: the raw-log, estimate and truth CSV formats (writers and streaming readers).
cubed_service_library(cubed_logfmt
  SOURCES csv_row.cpp drive_columns.cpp raw_log.cpp state_log.cpp
  PUBLIC fmt::fmt)
