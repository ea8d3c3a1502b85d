// Explicit instantiations declared in theta_d_instances.hpp.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positive in Eigen rcond
#endif
#include "theta_d_instances.hpp"

template class thetad::ThetaDController<thetad::test::AffineSdcModel<6, 2>>;
template class thetad::ThetaDController<thetad::test::AffineSdcModel<Eigen::Dynamic, Eigen::Dynamic>>;
template class thetad::ThetaDController<thetad::test::BlockSdcModel<6, 2>>;
template class thetad::ThetaDController<thetad::test::BlockSdcModel<Eigen::Dynamic, Eigen::Dynamic>>;
