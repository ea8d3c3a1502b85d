// reference/src/sdre.cpp -- the one explicit instantiation of SdreController for the
// paper's RLV model (declared extern in thetad/reference/sdre.hpp).
#include "thetad/reference/sdre.hpp"

namespace thetad::reference {
template class SdreController<RlvAttitudeModel>;
}  // namespace thetad::reference
