// thetad/thetad.hpp -- umbrella header: everything public in thetad::core.
#pragma once

#include "thetad/care.hpp"
#include "thetad/lapack_backend.hpp"
#include "thetad/lyapunov.hpp"
#include "thetad/lyapunov_operator.hpp"
#include "thetad/sdc_model.hpp"
#include "thetad/theta_d.hpp"
#include "thetad/rlv_model.hpp"
