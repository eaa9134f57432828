# cube-balancer: the motor/brake controller (reads the state segment, drives the actuator).
# cubed_balancer is everything but main, so tests drive the same code.
# GpioOutput on the libgpiod API the build found (CUBED_GPIOD_API); its test compiles the same
# sources against the double of that API (tests/balancer/gpio_output_test.cpp).
set(CUBED_GPIO_OUTPUT_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/gpio_output_common.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/gpio_output_v${CUBED_GPIOD_API}.cpp
    CACHE INTERNAL "GpioOutput's sources, which its test compiles against the libgpiod double")
# The hardware actuator and the safe-off over those lines, which the kill -9 test compiles
# against the double too (tests/balancer/safe_off_test.cpp).
set(CUBED_BALANCER_HW_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sysfs_pwm.cpp ${CMAKE_CURRENT_SOURCE_DIR}/hardware_actuator.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/safe_off.cpp ${CUBED_GPIO_OUTPUT_SOURCES}
    CACHE INTERNAL "The hardware actuator's and the safe-off's sources")
add_library(cubed_balancer STATIC
  balancer_config.cpp
  control_law.cpp
  safety.cpp
  excitation.cpp
  mode_machine.cpp
  sim_actuator.cpp
  ${CUBED_BALANCER_HW_SOURCES}
  make_actuator.cpp
  balancer_loop.cpp
  lqr_design.cpp)
target_include_directories(cubed_balancer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/service)
target_link_libraries(cubed_balancer PUBLIC cubed::shm cubed_config cubed_rt cubed_hw Eigen3::Eigen fmt::fmt
                      PRIVATE cubed_gpiod PkgConfig::GPIOD)

add_executable(cube-balancer main.cpp)
target_link_libraries(cube-balancer PRIVATE cubed_balancer cubed_cli fmt::fmt)
install(TARGETS cube-balancer RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
cubed_add_manpage(cube-balancer "jump the cube up from a face and balance it")

add_executable(cube-balancer-lqr lqr_main.cpp)
target_link_libraries(cube-balancer-lqr PRIVATE cubed_balancer cubed_sim cubed_cli fmt::fmt)
# The README has operators run it to tune the gains on the cube.
install(TARGETS cube-balancer-lqr RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
cubed_add_manpage(cube-balancer-lqr "compute the balancer's state-feedback gains")
