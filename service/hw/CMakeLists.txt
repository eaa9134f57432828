# cubed_hw: the Linux hardware behind the service's two interfaces (i2c_bus.hpp, data_ready.hpp),
# the transfer plan over the bus (i2c_sequencer.hpp), and the kernel adapters' rules the fake
# bus enforces (i2c_adapter_model.hpp).
# cubed::shm for the one clock of the system (<cubed/shm/clock.hpp>), nothing else of it.
cubed_service_library(cubed_hw
  SOURCES i2c_sequencer.cpp bus_meter.cpp i2c_adapter_model.cpp linux_i2c_bus.cpp gpio_chip_spec.cpp timerfd_data_ready.cpp
  PUBLIC fmt::fmt cubed::shm)

# cubed_gpiod: everything that calls libgpiod (the data-ready line, the chip lookup that
# cube-balancer's outputs share), on the API the build found: a _v1.cpp (libgpiod 1.6) or a
# _v2.cpp (libgpiod 2) beside the API-neutral _common.cpp (CUBED_GPIOD_API, top-level
# CMakeLists.txt). The tests compile the same sources against a double of that API instead
# (tests/hw/fake_gpiod_v1.cpp, fake_gpiod_v2.cpp), so they run without a GPIO chip; with
# libgpiod 2 the double also stands for /dev (gpiochip_devices.cpp).
set(CUBED_GPIOD_SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/gpiod_chip_common.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/gpiod_chip_v${CUBED_GPIOD_API}.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/gpiod_data_ready_common.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/gpiod_data_ready_v${CUBED_GPIOD_API}.cpp
    CACHE INTERNAL "the libgpiod backend's sources, which the tests compile against the double")
add_library(cubed_gpiod ${CUBED_GPIOD_SOURCES})
if(CUBED_GPIOD_API EQUAL 2)
  target_sources(cubed_gpiod PRIVATE gpiochip_devices.cpp)
endif()
target_link_libraries(cubed_gpiod PUBLIC cubed_hw PRIVATE PkgConfig::GPIOD)
