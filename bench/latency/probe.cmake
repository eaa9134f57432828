# cubed_latency_probe: start cubed and record it from outside (child process, ring recorder,
# exact statistics, the machine-stall probe). Shared by bench/latency and tests/latency; whichever directory is
# configured first defines it (the bench may be off, CUBED_BUILD_BENCH=OFF, the tests too).
if(NOT TARGET cubed_latency_probe)
  set(_probe ${PROJECT_SOURCE_DIR}/bench/latency/probe)
  add_library(cubed_latency_probe STATIC ${_probe}/child_process.cpp ${_probe}/ring_recorder.cpp
              ${_probe}/exact_stats.cpp ${_probe}/stall_probe.cpp
              ${_probe}/wake_path.cpp)
  target_include_directories(cubed_latency_probe PUBLIC ${_probe})
  target_link_libraries(cubed_latency_probe PUBLIC cubed::shm Threads::Threads)
endif()
