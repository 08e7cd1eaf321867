// liedyn/ident/frames.hpp — the frame conventions a log may use, and their
// conversion to liedyn's (docs/conventions.md: E with 3^E up, B with 3^B
// along the thrust; docs/identification.md, "Frames").
//
// Earth frames: ENU (x east, y north, z up) is liedyn's E. NED (x north,
// y east, z down) converts by the proper rotation (det +1)
//     P = [[0 1 0], [1 0 0], [0 0 -1]],   v_ENU = P v_NED,
// i.e. swap x and y and negate z (P = P^T = P^-1: a half turn about
// (1, 1, 0)/sqrt 2).
// Body frames: FLU (x forward, y left, z up) is liedyn's B. FRD (x forward,
// y right, z down) converts by
//     T = diag(1, -1, -1),                v_FLU = T v_FRD,
// i.e. negate y and z (a half turn about x).
// Attitude: R_NED_FRD maps FRD coordinates to NED ones; then
//     R_ENU_FLU = P R_NED_FRD T,
// since v_ENU = P v_NED = P R_NED_FRD v_FRD = P R_NED_FRD T v_FLU. (The
// shorter T R T maps FLU to NWU — north, west, up — which also has its z up
// but differs from ENU by a quarter turn of yaw; liedyn uses ENU so that
// positions, velocities and attitude agree.) As quaternions,
// q_ENU_FLU = q_P (x) q_NED_FRD (x) q_T with q_T = (w 0, x 1, y 0, z 0) and
// q_P = (0, 1/sqrt 2, 1/sqrt 2, 0). A vehicle level and nose north has
// R_NED_FRD = I and R_ENU_FLU = P T = Rz(+90 deg): nose along ENU's y, north.
// Angular velocities are vectors of the body or earth frame and convert by T
// or P like any other; a rotor speed signed about 3^B changes sign with FRD.
#pragma once

#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace liedyn::ident {

enum class EarthFrame { kENU, kNED };
enum class BodyFrame { kFLU, kFRD };

/// "ENU" / "NED", "FLU" / "FRD".
std::string_view frameName(EarthFrame f);
std::string_view frameName(BodyFrame f);

/// P: NED -> ENU coordinates (see the header comment).
inline Eigen::Matrix3d nedToEnu() {
  Eigen::Matrix3d P;
  P << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  return P;
}
/// T: FRD -> FLU coordinates.
inline Eigen::Matrix3d frdToFlu() { return Eigen::Vector3d(1, -1, -1).asDiagonal(); }

/// An earth-frame vector in liedyn's E (ENU).
inline Eigen::Vector3d toEnu(const Eigen::Vector3d& v, EarthFrame from) {
  return from == EarthFrame::kENU ? v : Eigen::Vector3d(v.y(), v.x(), -v.z());
}
/// A body-frame vector in liedyn's B (FLU).
inline Eigen::Vector3d toFlu(const Eigen::Vector3d& v, BodyFrame from) {
  return from == BodyFrame::kFLU ? v : Eigen::Vector3d(v.x(), -v.y(), -v.z());
}
/// q_EB of a log whose attitude maps `body` coordinates to `earth` ones, as
/// liedyn's q_ENU_FLU = q_P (x) q (x) q_T (only the factors that apply).
Eigen::Quaterniond toEnuFlu(const Eigen::Quaterniond& q, EarthFrame earth, BodyFrame body);

/// R = Rz(yaw) Ry(pitch) Rx(roll) (intrinsic z-y'-x'', aerospace ZYX), angles in rad.
Eigen::Quaterniond fromRollPitchYaw(double roll, double pitch, double yaw);

}  // namespace liedyn::ident
