// thetad/thetad.hpp -- umbrella header: everything public in thetad::core.
#pragma once

#include "thetad/care.hpp"
#include "thetad/lyapunov.hpp"
