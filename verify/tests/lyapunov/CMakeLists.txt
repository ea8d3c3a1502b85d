# General Lyapunov solver (core/include/thetad/lyapunov.hpp): units and verification specs.
thetad_add_gtest(lyapunov_unit_test
  SOURCES lyapunov_unit_test.cpp
  LIBS thetad::core
  LABELS unit)

# Properties on seeded random matrices and agreement with SLICOT SB03MD.
thetad_add_catch_spec(lyapunov_spec
  SOURCES lyapunov_spec.cpp
  LIBS thetad::core thetad_slicot_oracle
  LABELS spec COST 50)  # the SB03MD comparison with ||L^-1|| takes ~50 s under ASan+UBSan
