// liedyn/lie/detail/quaternion_product.hpp — the renormalised Hamilton
// product behind SO3::compose.
//
//   a (x) b  (Hamilton product; memory order x, y, z, w as Eigen)
//   times f = 2 - (|a|^2 + |b|^2)/2.
//
// Why this factor: for |a|^2 = 1 + e_a and |b|^2 = 1 + e_b it equals
// (3 - |a|^2 |b|^2)/2, the Newton step of 1/sqrt on the product's norm
// |a (x) b|^2 = |a|^2 |b|^2, up to (e_a e_b)/2, and
// |f (a (x) b)|^2 = 1 - (3/4)(e_a + e_b)^2 + e_a e_b + O(e^3): the norm error
// goes from O(e) to O(e^2), as with the factor taken from the product's own
// norm (the compose of commit 81e5368). The difference is where the factor
// comes from: the inputs' norms are formed while the product is, so a chain
// R <- R (x) b waits for the product and one multiplication, not for the
// product, its norm and then the multiplication (BM_Step in so3_bench;
// docs/performance.md, "Issue 11").
//
// The double version (SSE2, the x86-64 baseline) broadcasts the components
// of b, the right factor, and keeps a as two packets (xy, zw), so the left
// factor, the one a chain R <- R exp(d) carries, enters through 16-byte loads
// (which the compiler's stores of it forward to) and two swaps; b is scaled
// by 1/2 (exact) and the factor is taken as 4 - |a|^2 - |b|^2, so no
// multiplication by 1/2 sits after |a|^2:
//   a (x) b = b_w a + b_x (a_w, a_z, -a_y, -a_x) + b_y (-a_z, a_w, a_x, -a_y)
//           + b_z (a_y, -a_x, a_w, -a_z)          (x, y, z, w components).
#pragma once

#include <Eigen/Geometry>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace liedyn::detail {

/// (a (x) b) (2 - (|a|^2 + |b|^2)/2) for any scalar (ceres::Jet included).
template <typename Scalar>
inline Eigen::Quaternion<Scalar> renormalizedProduct(const Eigen::Quaternion<Scalar>& a,
                                                     const Eigen::Quaternion<Scalar>& b) {
  const Scalar f = Scalar(2) - Scalar(0.5) * (a.coeffs().squaredNorm() + b.coeffs().squaredNorm());
  Eigen::Quaternion<Scalar> p = a * b;
  p.coeffs() *= f;
  return p;
}

#if defined(__SSE2__)
/// The same for double, in SSE2 packets (the header's comment): the same
/// value as the template to a few ulps (the sums are taken in another order).
inline Eigen::Quaterniond renormalizedProduct(const Eigen::Quaterniond& a,
                                              const Eigen::Quaterniond& b) {
  const double* pa = a.coeffs().data();
  const double* pb = b.coeffs().data();
  const __m128d a_xy = _mm_loadu_pd(pa), a_zw = _mm_loadu_pd(pa + 2);
  const __m128d b_xy = _mm_loadu_pd(pb), b_zw = _mm_loadu_pd(pb + 2);
  // 4 - |a|^2 - |b|^2 in both lanes; the |b|^2 part does not wait for a.
  const __m128d nb = _mm_add_pd(_mm_mul_pd(b_xy, b_xy), _mm_mul_pd(b_zw, b_zw));
  const __m128d four_minus_nb = _mm_sub_pd(_mm_set1_pd(4.0), _mm_add_pd(nb, _mm_shuffle_pd(nb, nb, 1)));
  const __m128d na = _mm_add_pd(_mm_mul_pd(a_xy, a_xy), _mm_mul_pd(a_zw, a_zw));
  const __m128d f = _mm_sub_pd(_mm_sub_pd(four_minus_nb, na), _mm_shuffle_pd(na, na, 1));
  // b/2 broadcast, with the signs of the formula in the header.
  const __m128d half = _mm_set1_pd(0.5);
  const __m128d h_xy = _mm_mul_pd(half, b_xy), h_zw = _mm_mul_pd(half, b_zw);
  const __m128d sign = _mm_set1_pd(-0.0);
  const __m128d nh_xy = _mm_xor_pd(h_xy, sign), nh_zw = _mm_xor_pd(h_zw, sign);
  const __m128d bx = _mm_unpacklo_pd(h_xy, h_xy);      // (b_x, b_x)/2
  const __m128d by_lo = _mm_unpackhi_pd(nh_xy, h_xy);  // (-b_y, b_y)/2
  const __m128d by_hi = _mm_unpackhi_pd(h_xy, nh_xy);  // (b_y, -b_y)/2
  const __m128d bz = _mm_unpacklo_pd(h_zw, nh_zw);     // (b_z, -b_z)/2
  const __m128d bw = _mm_unpackhi_pd(h_zw, h_zw);      // (b_w, b_w)/2
  const __m128d s_xy = _mm_shuffle_pd(a_xy, a_xy, 1);  // (a_y, a_x)
  const __m128d s_zw = _mm_shuffle_pd(a_zw, a_zw, 1);  // (a_w, a_z)
  const __m128d p_xy = _mm_add_pd(_mm_add_pd(_mm_mul_pd(bw, a_xy), _mm_mul_pd(bx, s_zw)),
                                  _mm_add_pd(_mm_mul_pd(by_lo, a_zw), _mm_mul_pd(bz, s_xy)));
  const __m128d p_zw = _mm_add_pd(_mm_sub_pd(_mm_mul_pd(bw, a_zw), _mm_mul_pd(bx, s_xy)),
                                  _mm_add_pd(_mm_mul_pd(by_hi, a_xy), _mm_mul_pd(bz, s_zw)));
  Eigen::Quaterniond out;
  _mm_storeu_pd(out.coeffs().data(), _mm_mul_pd(p_xy, f));
  _mm_storeu_pd(out.coeffs().data() + 2, _mm_mul_pd(p_zw, f));
  return out;
}
#endif

}  // namespace liedyn::detail
