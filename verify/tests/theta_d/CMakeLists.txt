# theta-D core tests (issue 3): GoogleTest units and Catch2 specs.
thetad_add_gtest(theta_d_test
  SOURCES theta_d_test.cpp theta_d_status_test.cpp rlv_model_test.cpp
  LIBS thetad::core thetad::reference LABELS unit)
