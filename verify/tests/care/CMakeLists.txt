# CARE solver (core/include/thetad/care.hpp): units, allocation proof, verification specs.
thetad_add_gtest(care_unit_test
  SOURCES care_unit_test.cpp
  LIBS thetad::core
  LABELS unit)

# Own executable: it replaces the global operator new/delete to count allocations.
thetad_add_gtest(care_alloc_test
  SOURCES care_alloc_test.cpp
  LIBS thetad::core
  LABELS unit)

# Properties on seeded random systems, SLICOT SB02MD oracle, CAREX (BB01AD) benchmarks.
thetad_add_catch_spec(care_spec
  SOURCES care_spec.cpp
  LIBS thetad::core thetad_slicot_oracle
  LABELS spec)
