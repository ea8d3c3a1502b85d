# Gain-scheduled PID baseline (reference/pid.hpp): unit tests, label unit.
thetad_add_gtest(thetad_pid_test SOURCES pid_test.cpp LIBS thetad::reference thetad_alloc_counter LABELS unit)
