#!/usr/bin/env python3
"""Derives the polynomial coefficients of include/liedyn/lie/detail/so3_kernels.hpp.

Every SO(3) closed form that liedyn evaluates is written in terms of three even
functions of the rotation angle theta, each a power series in theta^2 that
converges fast on the principal range theta in [0, pi]:

  S(y) = sin(x) / x                 with x = theta/2, y = x^2 in [0, pi^2/4]
  C(y) = cos(x)                     with x = theta/2, y = x^2 in [0, pi^2/4]
  B(z) = (1 - sin(t)/t) / t^2       with t = theta,   z = t^2 in [0, pi^2]
  D(z) = (1 - (t/2) cot(t/2)) / t^2 with t = theta,   z = t^2 in [0, pi^2]

From them: sin(theta)/theta = S*C, (1 - cos(theta))/theta^2 = S^2/2 and
(theta - sin(theta))/theta^3 = B, and D is the coefficient of hat(w)^2 in
Jr^-1 (see docs/lie-groups.md). Written in y and z
the functions are entire and need neither a square root nor a small-angle
branch: the value *and* the derivative at theta = 0 come out of the same
polynomial, which is what a ceres::Jet needs at the identity.

Each is approximated by its Chebyshev interpolant on its range (degree 8 for S
and C, 9 for B, 14 for D, whose pole at theta = 2 pi slows convergence: the
lowest degrees whose error is below 1/20 of an ulp of 1)
(mpmath.chebyfit, 50 significant digits), written in monomial form for Horner
evaluation. The script prints the C++ arrays and the max approximation error;
run it again to check or to change the degree:

    python3 scripts/derive_so3_kernels.py
"""
from mpmath import mp, mpf, sin, cos, sqrt, acos, pi, chebyfit, nstr

mp.dps = 50


def sinc_half(y):
    if y == 0:
        return mpf(1)
    x = sqrt(y)
    return sin(x) / x


def cos_half(y):
    return cos(sqrt(y))


def jr_quadratic(z):
    if z == 0:
        return mpf(1) / 6
    t = sqrt(z)
    return (1 - sin(t) / t) / z


def jr_inv_quadratic(z):
    if z == 0:
        return mpf(1) / 12
    x = sqrt(z) / 2
    return (1 - x * cos(x) / sin(x)) / z


def log_factor(u):
    # theta / sin(theta/2) as a function of u = 1 - cos(theta/2) in [0, 1]
    # (theta in [0, pi]): 2 acos(1 - u) / sqrt(u (2 - u)); analytic on [0, 1],
    # its nearest singularity at u = 2 (theta = 2 pi), so it needs degree 21
    # (SO3::log, issue 11).
    if u == 0:
        return mpf(2)
    w = 1 - u
    return 2 * acos(w) / sqrt(1 - w * w)


def emit(name, f, upper, degree, what):
    coeffs, err = chebyfit(f, [0, upper], degree + 1, error=True)
    ascending = list(reversed(coeffs))
    print(f"// {what}; max |error| on the range = {nstr(err, 3)}")
    print(f"inline constexpr double {name}[{degree + 1}] = {{")
    for c in ascending:
        print(f"    {nstr(c, 17, min_fixed=0, max_fixed=0)},")
    print("};")


emit("kSincHalfCoeffs", sinc_half, pi**2 / 4, 8, "S(y) = sin(sqrt y)/sqrt y, y in [0, pi^2/4]")
emit("kCosHalfCoeffs", cos_half, pi**2 / 4, 8, "C(y) = cos(sqrt y), y in [0, pi^2/4]")
emit("kJrQuadCoeffs", jr_quadratic, pi**2, 9, "B(z) = (1 - sin(sqrt z)/sqrt z)/z, z in [0, pi^2]")
emit("kJrInvQuadCoeffs", jr_inv_quadratic, pi**2, 14, "D(z) = (1 - (sqrt z/2) cot(sqrt z/2))/z, z in [0, pi^2]")
emit("kLogCoeffs", log_factor, 1, 21,
     "L(u) = theta/sin(theta/2) = 2 acos(1 - u)/sqrt(1 - (1 - u)^2), u = 1 - cos(theta/2) in [0, 1]")
