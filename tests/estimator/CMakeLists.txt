set(_est_tests geometry sign calibration baseline_mode plausibility fused_accuracy robustness)
foreach(_t IN LISTS _est_tests)
  cubed_add_gtest(NAME estimator_${_t}_test SOURCES ${_t}_test.cpp LIBS cubed_estimator)
endforeach()
# The frequency response is offline code, outside the real-time library.
target_link_libraries(estimator_fused_accuracy_test PRIVATE cubed_offline)
# Its own executable: the allocation counter (tests/support) replaces the global allocator.
cubed_add_gtest(NAME estimator_no_alloc_test SOURCES no_alloc_test.cpp LIBS cubed_estimator cubed_alloc_counter)
