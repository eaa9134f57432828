# cubeid: system identification of the cube's body equation (docs/physics.md §5) by linear least
# squares over recorded logs; writes the [estimator.model] table the model mode reads.
# The least squares are the project's one solver (offline/least_squares.hpp), as cubecal's are.
add_library(cubeid_core STATIC id_log.cpp dynamics_fit.cpp model_toml.cpp)
target_include_directories(cubeid_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cubeid_core PUBLIC cubed_offline cubed_logfmt cubed::shm fmt::fmt PRIVATE cubed_recording_input)

add_executable(cubeid main.cpp)
target_link_libraries(cubeid PRIVATE cubeid_core cubed_config cubed_cli)
install(TARGETS cubeid RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
cubed_add_manpage(cubeid "identify the cube's dynamics from a recording")
