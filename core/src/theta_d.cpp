// Non-template parts of thetad/theta_d.hpp.
#include "thetad/theta_d.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace thetad {

template class LyapunovOperator<9>;
template class LyapunovOperator<Eigen::Dynamic>;

const char* to_string(ControlStatus status) noexcept {
  switch (status) {
    case ControlStatus::Ok: return "Ok";
    case ControlStatus::NonFiniteInput: return "NonFiniteInput";
    case ControlStatus::NonFiniteModel: return "NonFiniteModel";
    case ControlStatus::NonFiniteResult: return "NonFiniteResult";
    case ControlStatus::RiccatiFailed: return "RiccatiFailed";
  }
  return "Unknown";
}

namespace detail {

void throw_invalid(const std::string& what) { throw std::invalid_argument(what); }

// |M - M^T| <= 100 eps max(1, max|M_ij|): rounding of a matrix typed in or formed
// as a product, not a genuinely unsymmetric input.
double symmetry_tolerance(double norm) noexcept {
  return 100.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, norm);
}

}  // namespace detail
}  // namespace thetad
