# cubed_add_component_dirs([ONLY dir...]): add every direct child directory that has a
# CMakeLists.txt (with ONLY and a non-empty list: only those). Each component (a driver, the
# estimator, one client, one test suite) is self-contained in its own directory, so adding a
# component never edits its parent's build file.
function(cubed_add_component_dirs)
  cmake_parse_arguments(PARSE_ARGV 0 arg "" "" "ONLY")
  file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
       CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
  list(SORT children)
  foreach(child IN LISTS children)
    if(arg_ONLY AND NOT child IN_LIST arg_ONLY)
      continue()
    endif()
    if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${child} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt)
      add_subdirectory(${child})
    endif()
  endforeach()
endfunction()
