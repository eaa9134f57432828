cubed_add_gtest(NAME hw_timerfd_data_ready_test SOURCES timerfd_data_ready_test.cpp LIBS cubed_hw)
cubed_add_gtest(NAME hw_linux_i2c_bus_test SOURCES linux_i2c_bus_test.cpp LIBS cubed_hw)
# The libgpiod backend's own sources compiled against a double of the libgpiod C API the build
# found (fake_gpiod_v1.cpp or fake_gpiod_v2.cpp, checked against that API's <gpiod.h>; no GPIO
# chip needed), for this test and GpioOutput's (tests/balancer): the request, edges,
# timestamps, lost edges, errors. Label `gpiod`: what preset gpiod2 runs.
add_library(cubed_gpiod_double STATIC fake_gpio_kernel.cpp fake_gpiod_v${CUBED_GPIOD_API}.cpp ${CUBED_GPIOD_SOURCES})
target_include_directories(cubed_gpiod_double PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           $<TARGET_PROPERTY:PkgConfig::GPIOD,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(cubed_gpiod_double PUBLIC cubed_hw)
cubed_add_gtest(NAME hw_gpiod_data_ready_test SOURCES gpiod_data_ready_test.cpp
                LIBS cubed_gpiod_double cubed_alloc_counter LABELS gpiod)
cubed_add_gtest(NAME hw_edge_gap_test SOURCES edge_gap_test.cpp LIBS cubed_hw)
cubed_add_gtest(NAME hw_i2c_sequencer_test SOURCES i2c_sequencer_test.cpp LIBS cubed_hw)
