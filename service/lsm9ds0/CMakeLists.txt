# cubed_lsm9ds0: the LSM9DS0 register map and configuration, the driver for the cube's two
# chips (over hw::I2cBus only) and pure decoding. The register-level fake chip is the
# simulator's (sim/fake_bus.hpp).
add_library(cubed_lsm9ds0
  driver.cpp
  driver_fault.cpp
)
target_include_directories(cubed_lsm9ds0 PUBLIC ${PROJECT_SOURCE_DIR}/service)
target_link_libraries(cubed_lsm9ds0 PUBLIC cubed_hw fmt::fmt)
