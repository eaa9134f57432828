# cubed_shm: the shared-memory state segment (header, seqlocked State/Stats, histograms, ring).
# The one interface shared by the service (writer), cubestat, the controller and outside
# controllers (find_package(cubed) + cubed::shm), so it also owns the package's installation
# (install component `shm`: `cmake --install <build> --component shm` installs just the package).
add_library(cubed_shm
  src/segment_error.cpp
  src/validation.cpp
  src/validation.hpp
  src/shm_object.cpp
  src/shm_object.hpp
  src/writer.cpp
  src/reader.cpp
  src/ring_cursor.cpp
  src/channel.cpp
  src/writer_process.cpp
  src/writer_view.cpp)
add_library(cubed::shm ALIAS cubed_shm)
set_target_properties(cubed_shm PROPERTIES EXPORT_NAME shm POSITION_INDEPENDENT_CODE ON)
target_compile_features(cubed_shm PUBLIC cxx_std_20)
target_include_directories(cubed_shm PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cubed_shm PUBLIC Boost::headers Threads::Threads rt)

install(TARGETS cubed_shm EXPORT cubedTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT shm
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT shm
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/cubed DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT shm)

set(CUBED_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/cubed)
install(EXPORT cubedTargets NAMESPACE cubed:: DESTINATION ${CUBED_CMAKE_DIR} COMPONENT shm)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/cubedConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cubedConfig.cmake INSTALL_DESTINATION ${CUBED_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cubedConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cubedConfig.cmake ${PROJECT_BINARY_DIR}/cubedConfigVersion.cmake
  DESTINATION ${CUBED_CMAKE_DIR} COMPONENT shm)

# cubed-shm.pc for controllers not built with CMake. Relocatable: the prefix is found from the
# file's own place, so the package unpacked anywhere (dpkg -x, a sysroot) still points at itself.
file(RELATIVE_PATH CUBED_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/cubed-shm.pc.in ${PROJECT_BINARY_DIR}/cubed-shm.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/cubed-shm.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT shm)
