"""The groups: constructors and their checks, Jacobian outputs, shape and dtype
rejection, vectorised forms equal to the scalar loop (bit for bit)."""

import pickle

import numpy as np
import pytest

import liedyn
from liedyn import SE3, SO3, SO3xR3


def bits(a):
    return np.asarray(a, dtype=np.float64).view(np.uint64)


def assert_bits_equal(a, b):
    np.testing.assert_array_equal(bits(a), bits(b))


@pytest.fixture
def rng():
    return np.random.default_rng(12)


def test_quaternion_order_is_w_x_y_z():
    R = SO3.exp([0.0, 0.0, np.pi / 2])  # 90 degrees about z
    q = R.quaternion()
    np.testing.assert_allclose(q, [np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)], atol=1e-15)
    assert R.is_approx(SO3.from_quaternion(q))
    np.testing.assert_allclose(R.act([1, 0, 0]), [0, 1, 0], atol=1e-15)


def test_constructors_agree(rng):
    w = rng.normal(size=3)
    w *= 1.2 / np.linalg.norm(w)  # an angle below pi: log(exp(w)) = w
    R = SO3.exp(w)
    assert SO3.from_matrix(R.matrix()).is_approx(R)
    axis, angle = R.to_axis_angle()
    assert SO3.from_axis_angle(axis, angle).is_approx(R)
    yaw, pitch, roll = R.to_yaw_pitch_roll()
    assert SO3.from_yaw_pitch_roll(yaw, pitch, roll).is_approx(R)
    assert SO3.from_quaternion_normalizing(3.0 * R.quaternion()).is_approx(R)
    np.testing.assert_allclose(R.log(), w, atol=1e-15)


@pytest.mark.parametrize("call, message", [
    (lambda: SO3.from_matrix(np.diag([1.0, 1.0, -1.0])), "SO3::fromMatrix"),
    (lambda: SO3.from_matrix(np.full((3, 3), np.nan)), "not a finite number"),
    (lambda: SO3.from_quaternion([0.0, 0.0, 0.0, 0.0]), "SO3::fromQuaternion"),
    (lambda: SO3.from_quaternion([2.0, 0.0, 0.0, 0.0]), "SO3::fromQuaternion"),
    (lambda: SO3.from_quaternion_normalizing([0.0, 0.0, 0.0, 0.0]), "SO3::fromQuaternionNormalizing"),
    (lambda: SO3.from_axis_angle([0.0, 0.0, 0.0], 1.0), "SO3::fromAxisAngle"),
    (lambda: SO3.from_yaw_pitch_roll(np.nan, 0.0, 0.0), "SO3::fromYawPitchRoll"),
    (lambda: SO3.right_jacobian_inverse([2 * np.pi, 0.0, 0.0]), "SO3::rightJacobianInverse"),
    (lambda: SE3.from_matrix(np.eye(4) + np.diag([0, 0, 0, 1.0])), "SE3::fromMatrix"),
    (lambda: SE3(SO3(), [np.inf, 0, 0]), "SE3: translation component 0"),
    (lambda: SO3xR3(SO3(), [0, np.nan, 0]), "SO3xR3: translation component 1"),
])
def test_invalid_input_is_a_value_error_with_the_cpp_message(call, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")) as info:
        call()
    assert isinstance(info.value, liedyn.InvalidArgument)


# SE3 and SO3xR3 from a quaternion (w, x, y, z), an axis-angle or ZYX
# angles: SO3's constructor for the rotation, so SO3's checks and messages,
# word for word; then the translation, checked finite.
def so3_error(call):
    with pytest.raises(ValueError) as info:
        call()
    assert isinstance(info.value, liedyn.InvalidArgument)
    return str(info.value)


@pytest.mark.parametrize("G, t", [(SE3, "t"), (SO3xR3, "s")])
def test_se3_and_so3xr3_constructors_from_rotation_data(G, t, rng):
    R = SO3.exp(rng.normal(size=3))
    p = rng.normal(size=3)
    for X in (G.from_quaternion(R.quaternion(), p), G.from_axis_angle(*R.to_axis_angle(), p),
              G.from_yaw_pitch_roll(*R.to_yaw_pitch_roll(), p)):
        assert isinstance(X, G)
        assert X.rotation().is_approx(R, 1e-14)
        assert_bits_equal(X.translation(), p)
    # the quaternion is (w, x, y, z): (cos 0.5, sin 0.5, 0, 0) turns 1 rad about x
    X = G.from_quaternion([np.cos(0.5), np.sin(0.5), 0.0, 0.0], p)
    np.testing.assert_allclose(X.rotation().log(), [1.0, 0.0, 0.0], atol=1e-15)
    # keyword names as documented
    assert G.from_quaternion(q=R.quaternion(), **{t: p}).rotation().is_approx(R, 1e-14)
    assert G.from_yaw_pitch_roll(0.3, 0.2, 0.1, **{t: p}).rotation().is_approx(
        SO3.from_yaw_pitch_roll(0.3, 0.2, 0.1), 0.0)
    # the same errors as SO3's, word for word
    name = G.__name__
    for bad_q in ([0.0, 0.0, 0.0, 0.0], [2.0, 0.0, 0.0, 0.0], [np.nan, 0.0, 0.0, 1.0]):
        assert so3_error(lambda: G.from_quaternion(bad_q, p)) == so3_error(lambda: SO3.from_quaternion(bad_q))
    assert so3_error(lambda: G.from_quaternion([1.0, 0, 0, 1e-4], p, tolerance=1e-9)) == \
        so3_error(lambda: SO3.from_quaternion([1.0, 0, 0, 1e-4], tolerance=1e-9))
    assert so3_error(lambda: G.from_axis_angle([0.0, 0.0, 0.0], 1.0, p)) == \
        so3_error(lambda: SO3.from_axis_angle([0.0, 0.0, 0.0], 1.0))
    assert so3_error(lambda: G.from_yaw_pitch_roll(np.nan, 0.0, 0.0, p)) == \
        so3_error(lambda: SO3.from_yaw_pitch_roll(np.nan, 0.0, 0.0))
    assert f"{name}: translation component 2" in so3_error(lambda: G.from_quaternion([1.0, 0, 0, 0], [0, 0, np.inf]))
    # shapes, named by the constructor and argument
    with pytest.raises(ValueError, match=rf"{name}.from_quaternion: q \(w, x, y, z\): expected shape \(4,\)"):
        G.from_quaternion([1.0, 0.0, 0.0], p)
    with pytest.raises(ValueError, match=rf"{name}.from_axis_angle: {t}: expected shape \(3,\), got \(2,\)"):
        G.from_axis_angle([1.0, 0.0, 0.0], 1.0, [0.0, 0.0])
    with pytest.raises(TypeError, match="complex128"):
        G.from_yaw_pitch_roll(0.0, 0.0, 0.0, np.zeros(3, dtype=complex))


def test_cpp_message_is_kept_whole():
    with pytest.raises(ValueError) as info:
        SO3.from_quaternion([0.0, 0.0, 0.0, 0.0])
    # the C++ text: function, quantity, value (docs/conventions.md, "Errors")
    assert str(info.value).startswith("SO3::fromQuaternion")


@pytest.mark.parametrize("call, exc, text", [
    (lambda: SO3.exp([1.0, 2.0]), ValueError, "SO3.exp: u: expected shape (3,), got (2,)"),
    (lambda: SO3.exp([[1.0, 2.0, 3.0]]), ValueError, "expected shape (3,), got (1, 3)"),
    (lambda: SO3.exp(np.array([1, 2, 3], dtype=complex)), TypeError, "dtype complex128"),
    (lambda: SO3.exp(np.array(["a", "b", "c"])), TypeError, "dtype <U1"),
    (lambda: SO3.exp(np.array([True, False, True])), TypeError, "dtype bool"),
    (lambda: SO3.from_matrix(np.eye(4)), ValueError, "expected shape (3, 3), got (4, 4)"),
    (lambda: SO3.from_quaternion([1.0, 0.0, 0.0]), ValueError, "(w, x, y, z): expected shape (4,)"),
    (lambda: SO3.exp_many(np.zeros((5, 4))), ValueError, "SO3.exp_many: w: expected shape (N, 3), got (5, 4)"),
    (lambda: SO3.exp_many(np.zeros(3)), ValueError, "expected shape (N, 3), got (3,)"),
    (lambda: SO3.log_many(np.zeros((2, 3))), ValueError, "expected shape (N, 4), got (2, 3)"),
    (lambda: SO3.matrix_many(np.zeros((2, 4), dtype=np.complex64)), TypeError, "complex64"),
    (lambda: SO3.from_matrix_many(np.zeros((2, 3))), ValueError, "expected shape (N, 3, 3)"),
    (lambda: SO3.act_many(np.tile([1.0, 0, 0, 0], (3, 1)), np.zeros((2, 3))), ValueError,
     "SO3.act_many: q: expected shape (2, 4), got (3, 4)"),
    (lambda: SE3.exp_many(np.zeros((2, 3))), ValueError, "expected shape (N, 6)"),
])
def test_wrong_shape_or_dtype_is_rejected_clearly(call, exc, text):
    with pytest.raises(exc) as info:
        call()
    assert text in str(info.value)


def test_integer_arrays_are_accepted_as_numbers():
    assert_bits_equal(SO3.exp(np.array([1, 0, 0])).quaternion(), SO3.exp([1.0, 0.0, 0.0]).quaternion())


def test_optional_jacobians_are_tuples(rng):
    w = rng.normal(size=3)
    R, J = SO3.exp(w, jacobian=True)
    assert isinstance(R, SO3) and J.shape == (3, 3)
    assert_bits_equal(J, SO3.right_jacobian(w))
    assert_bits_equal(R.quaternion(), SO3.exp(w).quaternion())
    u, Jl = R.log(jacobian=True)
    assert_bits_equal(Jl, SO3.right_jacobian_inverse(u))
    S = SO3.exp(rng.normal(size=3))
    RS, Ja, Jb = R.compose(S, jacobians=True)
    assert_bits_equal(Ja, S.matrix().T)
    assert_bits_equal(Jb, np.eye(3))
    v = rng.normal(size=3)
    Rv, JR, Jv = R.act(v, jacobians=True)
    assert_bits_equal(Jv, R.matrix())
    assert_bits_equal(Rv, R.act(v))
    inv, Jinv = R.inverse(jacobian=True)
    assert_bits_equal(Jinv, -R.matrix())
    X, JX = SE3.exp(rng.normal(size=6), jacobian=True)
    assert JX.shape == (6, 6)


def test_jacobian_of_exp_by_finite_differences(rng):
    # exp(w + d) ~ exp(w) exp(Jr(w) d): the tangent-space derivative
    w = rng.normal(size=3)
    R, J = SO3.exp(w, jacobian=True)
    eps = 1e-6
    for k in range(3):
        d = np.zeros(3)
        d[k] = eps
        fd = (SO3.exp(w + d).rminus(SO3.exp(w - d))) / (2 * eps)
        np.testing.assert_allclose(fd, J[:, k], atol=1e-8)


def test_hat_vee_plus_minus_interpolate(rng):
    w = rng.normal(size=3)
    W = SO3.hat(w)
    np.testing.assert_array_equal(W, -W.T)
    assert_bits_equal(SO3.vee(W), w)
    a, b = SO3.exp(rng.normal(size=3)), SO3.exp(rng.normal(size=3))
    d = b.rminus(a)
    assert a.rplus(d).is_approx(b)
    assert a.plus(d).is_approx(b)
    assert_bits_equal(b.minus(a), d)
    assert b.lminus(a).shape == (3,)
    assert a.lplus(b.lminus(a)).is_approx(b)
    assert SO3.interpolate(a, b, 0.0).is_approx(a)
    assert SO3.interpolate(a, b, 1.0).is_approx(b, 1e-12)
    assert abs(SO3.angular_distance(a, b) - np.linalg.norm(d)) < 1e-15
    X = SE3.exp(rng.normal(size=6))
    Y = SE3.exp(rng.normal(size=6))
    assert X.rplus(Y.rminus(X)).is_approx(Y, 1e-10)
    assert SE3.interpolate(X, Y, 1.0).is_approx(Y, 1e-10)
    P = SO3xR3.exp(rng.normal(size=6))
    np.testing.assert_allclose(SO3xR3.interpolate(SO3xR3(), P, 0.5).translation(), 0.5 * P.translation(),
                               atol=1e-15)


def test_se3_act_and_matrix(rng):
    X = SE3.exp(rng.normal(size=6))
    p = rng.normal(size=3)
    T = X.matrix()
    np.testing.assert_allclose(X.act(p), T[:3, :3] @ p + T[:3, 3], atol=1e-14)
    out, JX, Jp = X.act(p, jacobians=True)
    assert JX.shape == (3, 6) and Jp.shape == (3, 3)
    assert SE3.from_matrix(T).is_approx(X)
    assert (X * X.inverse()).is_approx(SE3())


def test_pickle_round_trips_exactly(rng):
    for X in (SO3.exp(rng.normal(size=3)), SE3.exp(rng.normal(size=6)), SO3xR3.exp(rng.normal(size=6))):
        Y = pickle.loads(pickle.dumps(X))
        assert type(Y) is type(X)
        assert_bits_equal(Y.log(), X.log())


# ---------------------------------------------------------------- vectorised

def test_exp_many_equals_the_scalar_loop(rng):
    w = rng.normal(size=(500, 3)) * 2.0
    w[0] = 0.0
    w[1] = [1e-9, 0, 0]
    w[2] = [np.pi, 0, 0]
    q = SO3.exp_many(w)
    assert q.shape == (500, 4) and q.dtype == np.float64
    assert_bits_equal(q, np.array([SO3.exp(wi).quaternion() for wi in w]))


def test_log_matrix_act_compose_many_equal_the_scalar_loop(rng):
    n = 300
    qa = SO3.exp_many(rng.normal(size=(n, 3)))
    qb = SO3.exp_many(rng.normal(size=(n, 3)))
    v = rng.normal(size=(n, 3))
    d = rng.normal(size=(n, 3))
    Ra = [SO3.from_quaternion(q) for q in qa]
    Rb = [SO3.from_quaternion(q) for q in qb]
    assert_bits_equal(SO3.log_many(qa), np.array([R.log() for R in Ra]))
    assert_bits_equal(SO3.matrix_many(qa), np.array([R.matrix() for R in Ra]))
    assert_bits_equal(SO3.act_many(qa, v), np.array([R.act(x) for R, x in zip(Ra, v)]))
    assert_bits_equal(SO3.act_many(Ra[0], v), np.array([Ra[0].act(x) for x in v]))
    assert_bits_equal(SO3.compose_many(qa, qb), np.array([(A * B).quaternion() for A, B in zip(Ra, Rb)]))
    assert_bits_equal(SO3.rplus_many(qa, d), np.array([R.rplus(x).quaternion() for R, x in zip(Ra, d)]))
    assert_bits_equal(SO3.rminus_many(qa, qb), np.array([A.rminus(B) for A, B in zip(Ra, Rb)]))
    assert_bits_equal(SO3.right_jacobian_many(d), np.array([SO3.right_jacobian(x) for x in d]))
    R = SO3.matrix_many(qa)
    assert_bits_equal(SO3.from_matrix_many(R), np.array([SO3.from_matrix(M).quaternion() for M in R]))
    u = rng.normal(size=(n, 6))
    T = SE3.exp_many(u)
    assert_bits_equal(T, np.array([SE3.exp(x).matrix() for x in u]))
    assert_bits_equal(SE3.log_many(T), np.array([SE3.from_matrix(M).log() for M in T]))


def test_vectorised_forms_check_rows_and_name_the_row():
    q = np.tile([1.0, 0.0, 0.0, 0.0], (4, 1))
    q[2] = [0.5, 0.0, 0.0, 0.0]
    with pytest.raises(ValueError, match=r"SO3.log_many: row 2: SO3::fromQuaternion"):
        SO3.log_many(q)
    R = np.tile(np.eye(3), (3, 1, 1))
    R[1, 0, 0] = np.nan
    with pytest.raises(ValueError, match=r"SO3.from_matrix_many: row 1: SO3::fromMatrix"):
        SO3.from_matrix_many(R)


def test_non_contiguous_and_float32_input_give_the_same_values(rng):
    w = rng.normal(size=(100, 6))[:, ::2]  # a strided view
    assert not w.flags.c_contiguous
    assert_bits_equal(SO3.exp_many(w), SO3.exp_many(np.ascontiguousarray(w)))
    w32 = w.astype(np.float32)
    assert_bits_equal(SO3.exp_many(w32), SO3.exp_many(w32.astype(np.float64)))


def test_help_shows_docstrings():
    assert "(w, x, y, z)" in SO3.__doc__
    assert "jacobian=True" in SO3.exp.__doc__
    assert "(N, 3)" in SO3.exp_many.__doc__
    assert "liedyn.ident" in liedyn.__doc__ and "liedyn.compare" in liedyn.__doc__
