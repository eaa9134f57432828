# cubed_lsm9ds0: the LSM9DS0 register map and configuration, the driver for the cube's two
# chips (over hw::I2cBus only) and pure decoding. The register-level fake chip is the
# simulator's (sim/fake_bus.hpp).
cubed_service_library(cubed_lsm9ds0
  SOURCES driver.cpp driver_fault.cpp
  PUBLIC cubed_hw fmt::fmt)
