# Online SDRE reference (issue 3, item 5).
thetad_add_gtest(sdre_test SOURCES sdre_test.cpp LIBS thetad::reference LABELS unit)
