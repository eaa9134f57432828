# cubed_rt: real-time process set-up, the loop's lock-free log queue and its drain thread,
# per-cycle jitter accounting (on the shared segment's bin scheme, hence cubed::shm), and the
# systemd watchdog thread that cubed and cube-balancer share (libsystemd's sd_notify).
cubed_service_library(cubed_rt
  SOURCES rt_setup.cpp scheduler_facts.cpp helper_thread.cpp log_drain.cpp jitter.cpp sd_watchdog.cpp
  PUBLIC cubed::shm fmt::fmt Threads::Threads
  PRIVATE PkgConfig::SYSTEMD)
