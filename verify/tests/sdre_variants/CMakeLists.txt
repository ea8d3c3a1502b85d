# SDRE variants (reference/): sign-function CARE, Newton–Kleinman with Schur fallback,
# allocation-free Bartels–Stewart, the variant controllers. Agreement with the Schur
# method, failure paths, zero allocations.
thetad_add_gtest(sdre_variants_random_test SOURCES random_systems_test.cpp
  LIBS thetad::reference LABELS unit)
thetad_add_gtest(sdre_variants_rlv_test SOURCES rlv_ascent_test.cpp
  LIBS thetad::reference LABELS unit COST 25)  # ~25 s along the ascent under ASan+UBSan
thetad_add_gtest(sdre_variants_failure_test SOURCES failure_and_alloc_test.cpp
  LIBS thetad::reference thetad_alloc_counter LABELS unit)
