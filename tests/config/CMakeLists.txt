cubed_add_gtest(NAME config_test SOURCES config_test.cpp LIBS cubed_config cubed_sim)
