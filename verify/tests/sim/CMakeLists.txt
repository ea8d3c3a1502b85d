# Truth simulation, vehicle, allocator, scenario catalog/loader and `thetad simulate`.
thetad_add_gtest(thetad_sim_truth_test SOURCES truth_model_test.cpp LIBS thetad::verify LABELS sim)
thetad_add_gtest(thetad_sim_allocator_test SOURCES allocator_test.cpp LIBS thetad::verify LABELS sim)
thetad_add_gtest(thetad_sim_catalog_test SOURCES catalog_test.cpp LIBS thetad::verify LABELS sim)
thetad_add_gtest(thetad_sim_flight_test SOURCES flight_test.cpp LIBS thetad::verify thetad_alloc_counter LABELS sim)
thetad_add_gtest(thetad_sim_cli_test SOURCES simulate_cli_test.cpp LIBS thetad::verify LABELS sim)
target_compile_definitions(thetad_sim_cli_test PRIVATE THETAD_EXE="$<TARGET_FILE:thetad>")
add_dependencies(thetad_sim_cli_test thetad)
thetad_add_gtest(thetad_sim_kinematics_test SOURCES kinematics_test.cpp LIBS thetad::verify LABELS sim)
