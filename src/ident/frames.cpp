// Implements liedyn/ident/frames.hpp.
#include "liedyn/ident/frames.hpp"

#include <cmath>

namespace liedyn::ident {

std::string_view frameName(EarthFrame f) { return f == EarthFrame::kENU ? "ENU" : "NED"; }
std::string_view frameName(BodyFrame f) { return f == BodyFrame::kFLU ? "FLU" : "FRD"; }

Eigen::Quaterniond toEnuFlu(const Eigen::Quaterniond& q, EarthFrame earth, BodyFrame body) {
  // q_P: the half turn about (1, 1, 0)/sqrt 2 (matrix P of the header);
  // q_T: the half turn about x (matrix T). Both are their own inverses.
  const double s = std::sqrt(0.5);
  const Eigen::Quaterniond q_P(0.0, s, s, 0.0);
  const Eigen::Quaterniond q_T(0.0, 1.0, 0.0, 0.0);
  Eigen::Quaterniond out = q;
  if (earth == EarthFrame::kNED) out = q_P * out;
  if (body == BodyFrame::kFRD) out = out * q_T;
  return out.normalized();
}

Eigen::Quaterniond fromRollPitchYaw(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .normalized();
}

}  // namespace liedyn::ident
