# Gain-scheduled PID baseline (reference/pid.hpp): unit tests, label unit.
thetad_add_gtest(thetad_pid_test SOURCES pid_test.cpp ../sim/alloc_counter.cpp LIBS thetad::reference LABELS unit)
