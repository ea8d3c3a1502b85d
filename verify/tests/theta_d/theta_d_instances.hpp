// The theta-D controllers of the test models that several test files use, compiled
// once (theta_d_instances.cpp) instead of in every file that uses them: a fixed-size
// controller instantiates the CARE, Lyapunov-operator and eigen solvers of its size,
// the bulk of a test file's compile time in the sanitized, instrumented build.
#pragma once

#include <Eigen/Core>

#include "test_models.hpp"
#include "thetad/theta_d.hpp"

extern template class thetad::ThetaDController<thetad::test::AffineSdcModel<6, 2>>;
extern template class thetad::ThetaDController<thetad::test::AffineSdcModel<Eigen::Dynamic, Eigen::Dynamic>>;
extern template class thetad::ThetaDController<thetad::test::BlockSdcModel<6, 2>>;
extern template class thetad::ThetaDController<thetad::test::BlockSdcModel<Eigen::Dynamic, Eigen::Dynamic>>;
