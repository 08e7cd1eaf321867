// liedyn/lie/so3.hpp — the rotation group SO(3).
//
// Storage: a unit quaternion (Eigen::Quaternion, memory order x, y, z, w).
// Tangent: the body angular increment w in R^3, with X (+) w = X exp(w)
// (right / body perturbation; docs/conventions.md). Every Jacobian is named
// J_out_in and follows that convention: out (+) J d ~ f(in (+) d).
//
// Sources (docs/lie-groups.md maps each function to its equation):
//   hat/vee           seed 001 eqs (21)-(24)
//   exp               seed 001 eq (55) (Rodrigues), evaluated with half angles
//   body update       seed 001 eq (63): R_{t+h} = R_t exp(hat(w) h) = rplus
//   Jr, Jl, inverses  Chirikjian (2011) vol. 2 §10.6; Sola, Deray, Atchuthan
//                     (2018) "A micro Lie theory", eqs (143)-(146)
//   ZYX angles        seed 000 eq (5.16), with its t13 sign typo corrected
#pragma once

#include <algorithm>
#include <cmath>
#include <iosfwd>
#include <numbers>
#include <ostream>
#include <random>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "liedyn/core/error.hpp"
#include "liedyn/core/scalar.hpp"
#include "liedyn/lie/detail/quaternion_product.hpp"
#include "liedyn/lie/detail/so3_kernels.hpp"

namespace liedyn {

/// Tolerance of the checked conversions on max |R^T R - I| (matrices) and on
/// | |q| - 1 | (quaternions). Round-off of a few thousand double compositions
/// stays near 1e-13; data printed with 10 significant digits errs by 5e-11.
/// Data of single precision (~1e-7) is rejected on purpose: project it with
/// nearestRotation() or SO3::fromQuaternionNormalizing() and say so.
inline constexpr double kRotationTolerance = 1e-9;

/// Below this cos(pitch) = |(r21, r22)| the ZYX angles are at gimbal lock
/// (pitch = +-90 deg) and roll is set to 0. Why 1e-15: the entries of a
/// rotation matrix computed in double carry ~3e-16 of round-off
/// (so3_accuracy_test), so below it (r21, r22) is noise and so is
/// atan2(r21, r22); setting roll to 0 there moves R by at most cos(pitch).
inline constexpr double kGimbalLockCosPitch = 1e-15;

/// The former small-angle threshold of SO3::log (|q.vec|^2 = sin^2(theta/2)
/// below which it used the series of 2 atan(u)/u). log no longer branches
/// there: it is one polynomial in 1 - w on the whole range (SO3::log). Kept
/// because code and tests name it as a point at which to check log.
inline constexpr double kLogSeriesMaxSinHalfSq = 1e-6;

/// Above this |w|^2 (|w| > 1e150) SO3::exp and rplus use the path that never
/// forms |w|^2. Why: |w|^2 overflows to Inf for |w| > sqrt(DBL_MAX) = 1.34e154,
/// and exp then returned NaN. Why 1e300: below it the products of the usual
/// path (|w|^2/4, (S/2)^2 |w|^2 in rplus) are at least 1e8 from overflow; the
/// large-angle path costs a sin and a cos, as every angle beyond pi does.
inline constexpr double kExpLargeAngleSq = 1e300;

template <typename Scalar>
struct AxisAngle {
  Eigen::Matrix<Scalar, 3, 1> axis;  ///< unit vector; e1 when angle == 0
  Scalar angle;                      ///< in [0, pi]
};

/// Yaw-pitch-roll (psi, theta, phi) of the ZYX sequence R = Rz(psi) Ry(theta) Rx(phi).
template <typename Scalar>
struct YawPitchRoll {
  Scalar yaw;    ///< psi   in (-pi, pi]
  Scalar pitch;  ///< theta in [-pi/2, pi/2]
  Scalar roll;   ///< phi   in (-pi, pi]; 0 at gimbal lock
};

template <typename Scalar_>
class SO3 {
 public:
  using Scalar = Scalar_;
  static constexpr int DoF = 3;      ///< dimension of the tangent space
  static constexpr int RepSize = 4;  ///< stored parameters (quaternion x, y, z, w)
  using Tangent = Eigen::Matrix<Scalar, 3, 1>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  using Jacobian = Eigen::Matrix<Scalar, 3, 3>;
  using Quaternion = Eigen::Quaternion<Scalar>;
  /// The same group over another scalar (e.g. a ceres::Jet).
  template <typename Other>
  using Rebind = SO3<Other>;

  /// The identity rotation.
  SO3() : q_(Quaternion::Identity()) {}
  static SO3 identity() { return SO3(); }

  // ---------------------------------------------------------------- algebra

  /// hat(w) v = w x v (seed 001 eqs (21), (23), (24)).
  static Matrix3 hat(const Tangent& w) {
    Matrix3 W;
    W << Scalar(0), -w.z(), w.y(),  //
        w.z(), Scalar(0), -w.x(),   //
        -w.y(), w.x(), Scalar(0);
    return W;
  }

  /// Inverse of hat (seed 001 eq (22)), read from the skew part
  /// (W - W^T)/2 so that it is exact for skew input and defined for any W.
  static Tangent vee(const Matrix3& W) {
    return Tangent(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1)) * Scalar(0.5);
  }

  /// Adjoint of the algebra, ad(u) v = [u, v] = u x v.
  static Jacobian ad(const Tangent& u) { return hat(u); }
  static Tangent bracket(const Tangent& u, const Tangent& v) { return u.cross(v); }

  // ------------------------------------------------------ exp, log, Jacobians

  /// exp(hat(w)) by Rodrigues (seed 001 eq (55)) in half-angle form:
  /// q = (cos(theta/2), sin(theta/2) w/theta) = (C, (S/2) w), no square root,
  /// no trigonometric call and, for theta <= pi, no branch but the
  /// large-angle test below (so3_kernels.hpp).
  /// J_R_w (optional) = Jr(w).
  /// For |w| > 1e150 (kExpLargeAngleSq) the half angle is found without
  /// forming |w|^2 (expLargeAngle), so the result is the true rotation, not
  /// NaN; the angle is reduced by std::sin/std::cos, exactly (not by
  /// fmod(theta, 2 pi), whose 2 pi is rounded). NaN in gives NaN out.
  static SO3 exp(const Tangent& w, Jacobian* J_R_w = nullptr) {
    const Scalar z = w.squaredNorm();
    if (value(z) > kExpLargeAngleSq) [[unlikely]] return expLargeAngle(w, J_R_w);
    const detail::HalfAngle<Scalar> h = detail::halfAngle<Scalar>(z);
    const Scalar half_sinc = Scalar(0.5) * h.sinc;
    if (J_R_w != nullptr) *J_R_w = rightJacobian(w);
    // |q|^2 = C^2 + (S/2)^2 |w|^2 = 1 to a few ulps (S and C each carry
    // ~1e-16): matrix() is invariant to that scale, and compose renormalises.
    return fromQuaternionUnchecked(
        Quaternion(h.cos, half_sinc * w.x(), half_sinc * w.y(), half_sinc * w.z()));
  }

  /// log: the w with |w| <= pi and exp(w) = *this. From the quaternion with
  /// w >= 0 (q and -q are one rotation): log = (theta / sin(theta/2)) v with
  /// theta / sin(theta/2) = L(u), u = 1 - cos(theta/2) = 1 - w, a polynomial
  /// (detail::kLogCoeffs, degree 21, Chebyshev fit of 2 acos(1-u)/sqrt(u(2-u))
  /// on [0, 1]: error 1.8e-17 against L >= 2, scripts/derive_so3_kernels.py).
  /// No sqrt, atan2 or division, and no small-angle branch: L is analytic on
  /// [0, 1] (its nearest singularity is u = 2, i.e. theta = 2 pi), so the
  /// same polynomial gives the value and, for Jets, the derivative at the
  /// identity (L(0) = 2, L'(0) = 2/3), where the closed form
  /// 2 atan2(|v|, w)/|v| is 0/0 and sqrt(|v|^2) has an infinite derivative.
  /// Accurate up to theta = pi (u = 1, L = pi), where the quaternion carries
  /// the axis, without the symmetric-part trick a matrix logarithm needs.
  /// Unlike atan2(|v|, w)/|v|, the polynomial is not invariant to the scale
  /// of q, so q is first divided by |q| by one Newton step of 1/sqrt,
  /// c = (3 - |q|^2)/2 (as renormalize()): for |q|^2 = 1 + e it errs by
  /// 3 e^2/8, below 1.5e-16 relative while | |q| - 1 | <= 1e-8, and ~1e-32 for
  /// the quaternions SO3 stores (| |q| - 1 | of a few ulps). For Jets it also
  /// makes the derivative along q itself zero at |q| = 1, as for the
  /// scale-invariant closed form. The only branch is the sign of w, the
  /// discontinuity of log itself at theta = pi. J_w_R (optional) = Jr^-1(w).
  /// Evaluated as L(u) v' = 2 v' + (u Q(u)) v' with v' = c v and
  /// Q(u) = (L(u) - 2)/u (the coefficients of L from the first on): the
  /// leading 2 v' is exact, so the roundings of Q and of the products act on
  /// the smaller term only (worst scaled error over 4e5 random rotations
  /// 3.9e-16, against 5.5e-16 for c L(u) v; so3_log_kernel_test).
  Tangent log(Jacobian* J_w_R = nullptr) const {
    static_assert(detail::kLogCoeffs[0] == 2.0, "L(0) = 2 exactly: the 2 v' term below");
    const double sign = value(q_.w()) < 0.0 ? -1.0 : 1.0;
    const Scalar c = sign * (Scalar(1.5) - Scalar(0.5) * q_.coeffs().squaredNorm());  // ~ +-1/|q|
    const Scalar u = Scalar(1.0) - c * q_.w();  // 1 - cos(theta/2), in [0, 1]
    const Scalar u_q = u * detail::polynomial<1>(detail::kLogCoeffs, u);  // L(u) - 2
    const Tangent v = c * q_.vec();
    const Tangent out = Scalar(2.0) * v + u_q * v;
    if (J_w_R != nullptr) *J_w_R = rightJacobianInverse(out);
    return out;
  }

  /// Right Jacobian (the dexp of the body convention):
  /// exp(w + d) ~ exp(w) exp(Jr(w) d).
  /// Jr = I - (1 - cos t)/t^2 hat(w) + (t - sin t)/t^3 hat(w)^2, t = |w|.
  static Jacobian rightJacobian(const Tangent& w) { return jacobianImpl(w, Scalar(-1)); }
  /// Left Jacobian: exp(w + d) ~ exp(Jl(w) d) exp(w); Jl(w) = Jr(-w).
  static Jacobian leftJacobian(const Tangent& w) { return jacobianImpl(w, Scalar(1)); }
  /// Jr^-1 = I + hat(w)/2 + (1 - (t/2) cot(t/2))/t^2 hat(w)^2, t = |w|.
  /// Defined for every t except the singularities t = 2 pi k, k >= 1 (RKMK's
  /// dexp^-1 may be asked for t > pi; that is legitimate). Checked: throws
  /// InvalidArgument where |t - 2 pi k| < 1.49e-8 * 2 pi k
  /// (detail::kJacobianInverseSingularTolerance: half of the digits would be
  /// round-off) and for t > 2^27, where every t is that close. The test is in
  /// the t > pi branch only, so it costs nothing for t <= pi. NaN passes
  /// through (docs/conventions.md, "Validation policy").
  static Jacobian rightJacobianInverse(const Tangent& w) {
    return jacobianInverseImpl(w, Scalar(0.5), "SO3::rightJacobianInverse");
  }
  /// Jr(w)^-1 v without forming the matrix (RKMK's dexp^-1 on a stage rate):
  /// v + (w x v)/2 + b w x (w x v), b = (1 - (t/2) cot(t/2))/t^2 as in
  /// rightJacobianInverse (the same kernel and the same singularity check);
  /// equal to rightJacobianInverse(w) * v up to rounding.
  static Tangent rightJacobianInverseTimes(const Tangent& w, const Tangent& v) {
    const Scalar b = detail::jrInvQuadratic<Scalar>(w.squaredNorm(), "SO3::rightJacobianInverse");
    const Tangent wv = w.cross(v);
    return v + Scalar(0.5) * wv + b * w.cross(wv);
  }
  /// Jl^-1(w) = Jr^-1(-w); checked as rightJacobianInverse.
  static Jacobian leftJacobianInverse(const Tangent& w) {
    return jacobianInverseImpl(w, Scalar(-0.5), "SO3::leftJacobianInverse");
  }
  /// The same without the singularity test: near t = 2 pi k the entries are
  /// huge and mostly round-off (2.6e16 at t = 2 pi), beyond 1.3e154 NaN.
  static Jacobian rightJacobianInverseUnchecked(const Tangent& w) {
    return jacobianInverseImpl(w, Scalar(0.5), nullptr);
  }
  static Jacobian leftJacobianInverseUnchecked(const Tangent& w) {
    return jacobianInverseImpl(w, Scalar(-0.5), nullptr);
  }

  // ------------------------------------------------------------ group law

  /// this * b. Applies a first-order renormalisation, the factor
  /// 2 - (|q_a|^2 + |q_b|^2)/2 (= (3 - |q_a|^2 |q_b|^2)/2, one Newton step of
  /// 1/sqrt on the product's norm, to O(e^2)), which changes a product of
  /// unit quaternions only at round-off (|q|^2 - 1 is ~1e-16) but keeps long
  /// products (integrators) on the group: |q| - 1 stays O(eps) instead of
  /// performing a random walk. The factor comes from the inputs' norms, not
  /// the product's, so that a chain R <- R b does not wait for the product's
  /// norm (detail::renormalizedProduct, quaternion_product.hpp).
  /// J_ab_a = Ad(b)^-1 = R_b^T, J_ab_b = I.
  SO3 compose(const SO3& b, Jacobian* J_ab_a = nullptr, Jacobian* J_ab_b = nullptr) const {
    if (J_ab_a != nullptr) *J_ab_a = b.matrix().transpose();
    if (J_ab_b != nullptr) J_ab_b->setIdentity();
    return fromQuaternionUnchecked(detail::renormalizedProduct(q_, b.q_));
  }
  SO3 operator*(const SO3& b) const { return compose(b); }
  SO3& operator*=(const SO3& b) { return *this = compose(b); }

  /// The inverse rotation; J_inv_R = -Ad(R) = -R.
  SO3 inverse(Jacobian* J_inv_R = nullptr) const {
    if (J_inv_R != nullptr) *J_inv_R = -matrix();
    return fromQuaternionUnchecked(q_.conjugate());
  }

  /// R v. J_Rv_R = -R hat(v), J_Rv_v = R.
  Vector3 act(const Vector3& v, Jacobian* J_Rv_R = nullptr, Jacobian* J_Rv_v = nullptr) const {
    if (J_Rv_R != nullptr || J_Rv_v != nullptr) {
      const Matrix3 R = matrix();
      if (J_Rv_R != nullptr) *J_Rv_R = -R * hat(v);
      if (J_Rv_v != nullptr) *J_Rv_v = R;
    }
    return q_ * v;
  }
  Vector3 operator*(const Vector3& v) const { return q_ * v; }

  /// Ad(R) w = vee(R hat(w) R^T) = R w.
  Jacobian Adj() const { return matrix(); }

  // -------------------------------------------------------- plus and minus

  /// Right plus: this * exp(d) — the body update of seed 001 eq (63).
  /// J_out_this = exp(d)^T (= Ad(exp d)^-1), J_out_d = Jr(d).
  SO3 rplus(const Tangent& d, Jacobian* J_out_this, Jacobian* J_out_d = nullptr) const {
    const SO3 e = exp(d, J_out_d);
    if (J_out_this != nullptr) *J_out_this = e.matrix().transpose();
    return compose(e);
  }
  /// The same, fused for integrators (the body update of every step and
  /// stage): q exp(d) = f (q (x) e), e = (C, (S/2) d), with the renormalisation
  /// factor f = (3 - |q|^2 |e|^2)/2 (one Newton step of 1/sqrt, as
  /// renormalize()) taken from the exact norm of the product,
  /// |q|^2 (C^2 + (S/2)^2 |d|^2), instead of re-measuring the result: |q|^2 is
  /// formed while the product is, so the chain from q to the next q is one
  /// product and one multiplication (BM_StepRplus in so3_bench; before, the
  /// factor multiplied C q and (S/2) (q (x) (0, d)) separately, one addition
  /// deeper). The result's own rounding is removed at the next update, so
  /// |q| - 1 stays at round-off (over 10^6 updates: <= 4.5e-16).
  SO3 rplus(const Tangent& d) const {
    const Scalar z = d.squaredNorm();
    if (value(z) > kExpLargeAngleSq) [[unlikely]] return compose(expLargeAngle(d));
    const detail::HalfAngle<Scalar> h = detail::halfAngle<Scalar>(z);
    const Scalar half_sinc = Scalar(0.5) * h.sinc;
    const Scalar half_norm_e = Scalar(0.5) * (h.cos * h.cos + half_sinc * half_sinc * z);  // |e|^2/2
    const Scalar factor = Scalar(1.5) - half_norm_e * q_.coeffs().squaredNorm();
    Quaternion out = q_ * Quaternion(h.cos, half_sinc * d.x(), half_sinc * d.y(), half_sinc * d.z());
    out.coeffs() *= factor;
    return fromQuaternionUnchecked(out);
  }
  /// Left plus: exp(d) * this.
  SO3 lplus(const Tangent& d) const { return exp(d).compose(*this); }
  /// Right minus: this (-) x = log(x^-1 this), so x.rplus(this.rminus(x)) == this.
  /// J_out_this = Jr^-1(out), J_out_x = -Jl^-1(out).
  Tangent rminus(const SO3& x, Jacobian* J_out_this = nullptr, Jacobian* J_out_x = nullptr) const {
    const Tangent out = x.inverse().compose(*this).log();
    if (J_out_this != nullptr) *J_out_this = rightJacobianInverse(out);
    if (J_out_x != nullptr) *J_out_x = -leftJacobianInverse(out);
    return out;
  }
  /// Left minus: log(this x^-1), so this == x.lplus(this.lminus(x)).
  Tangent lminus(const SO3& x) const { return compose(x.inverse()).log(); }

  /// Geodesic interpolation a exp(t log(a^-1 b)): a at t = 0, b at t = 1,
  /// constant body rate in between (the shorter arc).
  static SO3 interpolate(const SO3& a, const SO3& b, const Scalar& t) {
    return a.rplus(t * b.rminus(a));
  }

  /// Rotation angle between a and b, in [0, pi].
  static Scalar angularDistance(const SO3& a, const SO3& b) { return b.rminus(a).norm(); }

  /// A rotation drawn from the uniform (Haar) distribution by Shoemake's
  /// method (Graphics Gems III, 1992, "Uniform random rotations").
  template <typename URBG>
  static SO3 sampleUniform(URBG& rng) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const double u1 = unit(rng), u2 = unit(rng), u3 = unit(rng);
    constexpr double kTwoPi = 2.0 * std::numbers::pi;
    const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
    return fromQuaternionUnchecked(Quaternion(Scalar(b * std::cos(kTwoPi * u3)),
                                              Scalar(a * std::sin(kTwoPi * u2)),
                                              Scalar(a * std::cos(kTwoPi * u2)),
                                              Scalar(b * std::sin(kTwoPi * u3))));
  }

  // ----------------------------------------------------------- conversions

  /// The rotation matrix R_EB (columns: body axes in E):
  /// R = I + s (w hat(v) + hat(v)^2) with s = 2/|q|^2, which is invariant to the
  /// scale of q, so the ulp-level norm error left in q does not reach R.
  /// 2/|q|^2 is taken as 2 (2 - |q|^2), exact to O((|q|^2 - 1)^2) ~ 1e-31 for
  /// the quaternions liedyn stores, without a division.
  /// Each diagonal entry, 1 - s(v_j^2 + v_k^2) = s(w^2 + v_i^2) - 1, is taken
  /// from whichever of the two sums is <= 1, which halves its rounding error
  /// near theta = pi (measured: max |R^T R - I|_F 1.2e-15 instead of 2.2e-15).
  Matrix3 matrix() const {
    const Scalar s = Scalar(2) * (Scalar(2) - q_.coeffs().squaredNorm());
    const Scalar x = q_.x(), y = q_.y(), z = q_.z(), w = q_.w();
    const Scalar ww = w * w * s, xx = x * x * s, yy = y * y * s, zz = z * z * s;
    const Scalar xy = x * y * s, xz = x * z * s, yz = y * z * s;
    const Scalar wx = w * x * s, wy = w * y * s, wz = w * z * s;
    const auto diagonal = [](const Scalar& with_w, const Scalar& without_w) {
      return value(with_w) <= value(without_w) ? with_w - Scalar(1) : Scalar(1) - without_w;
    };
    Matrix3 R;
    R << diagonal(ww + xx, yy + zz), xy - wz, xz + wy,  //
        xy + wz, diagonal(ww + yy, xx + zz), yz - wx,    //
        xz - wy, yz + wx, diagonal(ww + zz, xx + yy);
    return R;
  }
  /// The unit quaternion (Hamilton, x y z w in memory, w = cos(theta/2)).
  const Quaternion& quaternion() const { return q_; }
  /// Pointer to the 4 stored parameters (x, y, z, w) — the Ceres ambient vector.
  const Scalar* data() const { return q_.coeffs().data(); }
  /// Writes the 4 ambient parameters (x, y, z, w).
  void toParameters(Scalar* p) const { Eigen::Map<Eigen::Matrix<Scalar, 4, 1>>{p} = q_.coeffs(); }

  /// Checked: every entry finite, max |R^T R - I| <= tolerance, det R > 0.
  static SO3 fromMatrix(const Matrix3& R, double tolerance = kRotationTolerance);
  /// No check: R must be a rotation. Shepperd's method, then normalised.
  static SO3 fromMatrixUnchecked(const Matrix3& R);

  /// Checked: finite, | |q| - 1 | <= tolerance; the stored quaternion is q/|q|.
  static SO3 fromQuaternion(const Quaternion& q, double tolerance = kRotationTolerance);
  /// Checked: finite and nonzero; any other norm is divided out, without
  /// overflow or underflow (components from ~1e-300 to ~1e300; scaled norm).
  static SO3 fromQuaternionNormalizing(const Quaternion& q);
  /// No check: q must be a unit quaternion. This is the constructor used on
  /// hot paths (exp, compose) where the unit norm holds by construction.
  static SO3 fromQuaternionUnchecked(const Quaternion& q) {
    SO3 out;
    out.q_ = q;
    return out;
  }

  /// Checked: finite axis of nonzero length (it is normalised by a scaled norm,
  /// so components near 1e200 or 1e-200 are fine), finite angle.
  static SO3 fromAxisAngle(const Vector3& axis, const Scalar& angle);
  AxisAngle<Scalar> toAxisAngle() const;

  /// R = Rz(yaw) Ry(pitch) Rx(roll): seed 000 eq (5.16) with the (1,3) entry
  /// t13 = c(psi) s(theta) c(phi) + s(psi) s(phi) (the seed prints "-").
  static SO3 fromYawPitchRoll(const Scalar& yaw, const Scalar& pitch, const Scalar& roll);
  /// Inverse of fromYawPitchRoll. Pitch comes from atan2(-r20, |(r21, r22)|),
  /// exact near +-90 deg. Near gimbal lock only one combination of yaw and
  /// roll is determined by R; roll = atan2(r21, r22) (0 when cos(pitch) <
  /// kGimbalLockCosPitch) and yaw is then read from R Rx(roll)^T, so the
  /// triple reproduces R to round-off, at and near the lock included.
  YawPitchRoll<Scalar> toYawPitchRoll() const;

  template <typename Other>
  SO3<Other> cast() const {
    return SO3<Other>::fromQuaternionUnchecked(q_.template cast<Other>());
  }

  /// Same rotation within tol (q and -q are the same rotation).
  bool isApprox(const SO3& other, double tol = 1e-12) const {
    return value((q_.coeffs() - other.q_.coeffs()).norm()) <= tol ||
           value((q_.coeffs() + other.q_.coeffs()).norm()) <= tol;
  }

 private:
  // One Newton step of q <- q / |q| for |q| ~ 1: q (3 - |q|^2)/2, which leaves
  // | |q|^2 - 1 | = O(e^2) + round-off when it was e before.
  static void renormalize(Quaternion& q) {
    q.coeffs() *= Scalar(1.5) - Scalar(0.5) * q.coeffs().squaredNorm();
  }

  // exp(w) for |w|^2 > kExpLargeAngleSq: theta/2 = (s/2) |w/s| with s =
  // max |w_i|, so neither |w|^2 (which overflows beyond 1.34e154) nor theta
  // (beyond DBL_MAX when every component is near it) is formed; q = (cos
  // theta/2, sin(theta/2) n) with the unit axis n = (w/s)/|w/s|. std::sin and
  // std::cos reduce the argument modulo 2 pi exactly (glibc), so the result is
  // the rotation of the double w. Jets: s is a constant; the derivatives are
  // those of the same formula.
  // Cold and out of line: inlined, its code (and a second copy of Jr) made GCC
  // stop inlining Jr into exp (BM_ExpWithJacobian 10.8 -> 21 ns, one run).
  [[gnu::cold, gnu::noinline]] static SO3 expLargeAngle(const Tangent& w,
                                                        Jacobian* J_R_w = nullptr) {
    using std::cos;
    using std::sin;
    if (J_R_w != nullptr) *J_R_w = rightJacobian(w);
    double largest = 0.0;
    for (int i = 0; i < 3; ++i) largest = std::max(largest, std::abs(value(w[i])));
    const Tangent u = w / Scalar(largest);
    const Scalar length = u.norm();  // in [1, sqrt 3]
    const Scalar half_angle = Scalar(0.5 * largest) * length;
    const Vector3 v = (sin(half_angle) / length) * u;
    return fromQuaternionUnchecked(Quaternion(cos(half_angle), v.x(), v.y(), v.z()));
  }

  // Jr (sign = -1) and Jl (sign = +1):
  // I + sign a hat(w) + b hat(w)^2, a = (1 - cos t)/t^2 = S^2/2, b = B(t^2),
  // with hat(w)^2 = w w^T - t^2 I.
  static Jacobian jacobianImpl(const Tangent& w, const Scalar& sign) {
    const Scalar z = w.squaredNorm();
    const Scalar s = detail::sincHalf<Scalar>(z);
    const Scalar a = sign * Scalar(0.5) * s * s;
    const Scalar b = detail::jrQuadratic<Scalar>(z);
    return quadraticForm(w, z, a, b);
  }
  // Jr^-1 (half = +1/2) and Jl^-1 (half = -1/2): I + half hat(w) + D hat(w)^2.
  // checked_as: the public name to report the singularity under, or nullptr.
  static Jacobian jacobianInverseImpl(const Tangent& w, const Scalar& half,
                                      const char* checked_as) {
    const Scalar z = w.squaredNorm();
    return quadraticForm(w, z, half, detail::jrInvQuadratic<Scalar>(z, checked_as));
  }
  // I + a hat(w) + b hat(w)^2 = (1 - b z) I + b w w^T + a hat(w), z = |w|^2,
  // written out entry by entry (Eigen's outer-product expression costs ~30%).
  static Jacobian quadraticForm(const Tangent& w, const Scalar& z, const Scalar& a,
                                const Scalar& b) {
    const Scalar c = Scalar(1) - b * z;
    const Scalar bx = b * w.x(), by = b * w.y(), bz = b * w.z();
    const Scalar ax = a * w.x(), ay = a * w.y(), az = a * w.z();
    const Scalar bxy = bx * w.y(), bxz = bx * w.z(), byz = by * w.z();
    Jacobian J;
    J << c + bx * w.x(), bxy - az, bxz + ay,  //
        bxy + az, c + by * w.y(), byz - ax,   //
        bxz - ay, byz + ax, c + bz * w.z();
    return J;
  }

  Quaternion q_;
};

/// The rotation nearest to M in the Frobenius norm, U diag(1, 1, det(U V^T)) V^T
/// from the SVD M = U Sigma V^T (Higham 1989, "Matrix nearness problems").
/// Throws InvalidArgument for non-finite M or rank < 2 (no unique answer).
Eigen::Matrix3d nearestRotation(const Eigen::Matrix3d& M);

template <typename Scalar>
std::ostream& operator<<(std::ostream& os, const SO3<Scalar>& R) {
  const auto& q = R.quaternion();
  return os << "SO3(w=" << q.w() << ", x=" << q.x() << ", y=" << q.y() << ", z=" << q.z() << ")";
}

// SO3<double> is instantiated in src/lie/so3.cpp but not declared extern
// here: with the declaration GCC stopped inlining exp and rplus into the
// integrators' stage loops (RKMK4 step 241 ns with it, 195 ns without,
// integrators_bench). The Jet instantiation, the costly one to compile, is.
#if LIEDYN_HAS_CERES_JET
extern template class SO3<Jet4>;
#endif

using SO3d = SO3<double>;

namespace detail {

/// The check of the checked (R, t) constructors of SE3 and SO3xR3: every
/// quaternion and translation component finite, else InvalidArgument naming it.
template <typename Scalar>
void requireFiniteRotationTranslation(const char* where, const SO3<Scalar>& R,
                                      const Eigen::Matrix<Scalar, 3, 1>& t) {
  const Eigen::Matrix<Scalar, 4, 1>& q = R.quaternion().coeffs();
  for (int i = 0; i < 4; ++i) {
    if (!isFiniteValue(q[i])) {
      throwInvalid(where, ": rotation quaternion component ", "xyzw"[i], " is ", value(q[i]),
                   ", not a finite number");
    }
  }
  for (int i = 0; i < 3; ++i) {
    if (!isFiniteValue(t[i])) {
      throwInvalid(where, ": translation component ", i, " is ", value(t[i]), ", not a finite number");
    }
  }
}

}  // namespace detail

}  // namespace liedyn

#include "liedyn/lie/detail/so3_conversions.hpp"
