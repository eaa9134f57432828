# cubed_service_library(NAME SOURCES file... [PUBLIC target...] [PRIVATE target...]): one of the
# service's static libraries. Its headers, like every service header, are included by folder
# ("estimator/fused.hpp"), so each library puts service/ on its users' include path.
function(cubed_service_library name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "SOURCES;PUBLIC;PRIVATE")
  add_library(${name} STATIC ${arg_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/service)
  target_link_libraries(${name} PUBLIC ${arg_PUBLIC} PRIVATE ${arg_PRIVATE})
endfunction()

include(${PROJECT_SOURCE_DIR}/cmake/add_subdirectories.cmake)
cubed_add_component_dirs()
