# The glue between the data flow's stages that the loop and the replay share.
cubed_add_gtest(NAME pipeline_drive_input_test SOURCES drive_input_test.cpp LIBS cubed_pipeline)
cubed_add_gtest(NAME pipeline_state_status_test SOURCES state_status_test.cpp LIBS cubed_pipeline)
