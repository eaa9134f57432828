# accuracy: estimator accuracy against the simulator's truth (scripts/accuracy.sh, `make accuracy`).
add_executable(accuracy accuracy_main.cpp error_metrics.cpp svg_plot.cpp)
target_include_directories(accuracy PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(accuracy PRIVATE cubed_offline cubecal_core cubed_config cubed::shm CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
