"""Bindings against the C++ library called from C++ (liedyn_py_reference, the
inputs passed as hexadecimal floats): the same doubles to the last bit."""

import numpy as np
import pytest

import liedyn
from liedyn import SE3, SO3, SO3xR3


def bits(a):
    return np.asarray(a, dtype=np.float64).ravel().view(np.uint64)


def same(a, b):
    np.testing.assert_array_equal(bits(a), bits(b))


@pytest.fixture
def rng():
    return np.random.default_rng(2026)


def test_so3_operations_bit_for_bit(cpp, rng):
    cases = []
    expected = []
    for scale in (1e-9, 1e-4, 0.5, 2.0, 3.1):
        w = rng.normal(size=3) * scale
        R, J = SO3.exp(w, jacobian=True)
        cases.append(("so3_exp", w))
        expected.append(np.concatenate([R.quaternion(), J.ravel()]))
        q = R.quaternion()
        u, Ju = SO3.from_quaternion(q).log(jacobian=True)
        cases.append(("so3_log", q))
        expected.append(np.concatenate([u, Ju.ravel()]))
        S = SO3.exp(rng.normal(size=3))
        cases.append(("so3_compose", np.concatenate([q, S.quaternion()])))
        expected.append(SO3.from_quaternion(q).compose(SO3.from_quaternion(S.quaternion())).quaternion())
        v = rng.normal(size=3)
        cases.append(("so3_act", np.concatenate([q, v])))
        expected.append(SO3.from_quaternion(q).act(v))
        M = R.matrix()
        cases.append(("so3_matrix", q))
        expected.append(SO3.from_quaternion(q).matrix())
        cases.append(("so3_from_matrix", M.ravel()))
        expected.append(SO3.from_matrix(M).quaternion())
        ypr = rng.uniform(-1.5, 1.5, size=3)
        Y = SO3.from_yaw_pitch_roll(*ypr)
        cases.append(("so3_ypr", ypr))
        expected.append(np.concatenate([Y.quaternion(), Y.to_yaw_pitch_roll()]))
        axis, angle = rng.normal(size=3), rng.uniform(-4, 4)
        cases.append(("so3_axis_angle", np.concatenate([axis, [angle]])))
        expected.append(SO3.from_axis_angle(axis, angle).quaternion())
        t = rng.uniform()
        cases.append(("so3_interpolate", np.concatenate([q, S.quaternion(), [t]])))
        expected.append(SO3.interpolate(SO3.from_quaternion(q), SO3.from_quaternion(S.quaternion()), t).quaternion())
        d = rng.normal(size=3)
        cases.append(("so3_rplus", np.concatenate([q, d])))
        expected.append(SO3.from_quaternion(q).rplus(d).quaternion())
        cases.append(("so3_jr_inv", w))
        expected.append(SO3.right_jacobian_inverse(w))
    got = cpp.run(cases)
    for (op, _), g, e in zip(cases, got, expected):
        assert not isinstance(g, str), f"{op}: C++ threw {g}"
        same(e, g)


def test_se3_and_so3xr3_bit_for_bit(cpp, rng):
    cases, expected = [], []
    for scale in (1e-6, 0.3, 2.5):
        u = rng.normal(size=6) * scale
        X, J = SE3.exp(u, jacobian=True)
        cases.append(("se3_exp", u))
        expected.append(np.concatenate([X.matrix().ravel(), J.ravel()]))
        T = X.matrix()
        cases.append(("se3_log", T.ravel()))
        expected.append(SE3.from_matrix(T).log())
        P = SO3xR3.exp(u)
        cases.append(("so3xr3_exp", u))
        expected.append(np.concatenate([P.rotation().quaternion(), P.translation()]))
    for (op, _), g, e in zip(cases, cpp.run(cases), expected):
        assert not isinstance(g, str), f"{op}: C++ threw {g}"
        same(e, g)


def test_errors_carry_the_cpp_message(cpp):
    msg = cpp.one("so3_from_matrix", *np.diag([1.0, 1.0, -1.0]).ravel())
    assert isinstance(msg, str)
    with pytest.raises(ValueError) as info:
        SO3.from_matrix(np.diag([1.0, 1.0, -1.0]))
    assert str(info.value) == msg
    msg = cpp.one("so3_jr_inv", 2 * np.pi, 0.0, 0.0)
    with pytest.raises(ValueError) as info:
        SO3.right_jacobian_inverse([2 * np.pi, 0.0, 0.0])
    assert str(info.value) == msg


@pytest.mark.parametrize("code, method, T, h", [(0, "rkmk4", 3.0, 0.01), (1, "lgvi", 3.0, 0.01),
                                                (2, "rkmk-dp45", 3.0, 1e-8)])
def test_free_body_integration_bit_for_bit(cpp, code, method, T, h):
    body = liedyn.FreeRigidBody.reference()
    R0, Pi0 = liedyn.FreeRigidBody.reference_state()
    if method == "rkmk-dp45":
        out = liedyn.integrate(body, method, R0, Pi0, [0.0, T], 0.0, atol=h, rtol=h)
    else:
        out = liedyn.integrate(body, method, R0, Pi0, [0.0, T], h)
    ref = cpp.one("free_body", code, T, h)
    same(np.concatenate([out["q"][-1], out["x"][-1]]), ref)


def test_quadcopter_flight_bit_for_bit(cpp):
    T, h, log_dt = 3.0, 2e-3, 0.01
    p = liedyn.quad.preset("hummingbird")
    circle = liedyn.quad.circle([0.0, 0.0, 1.0], 1.0, 0.5)
    start = (SO3xR3(SO3(), circle(0.0)["s"]), np.zeros(6))
    log = liedyn.quad.simulate(p, "geometric", circle, T=T, h=h, log_dt=log_dt, method="rkmk4", start=start)
    ref = cpp.one("quad_circle", T, h, log_dt)
    assert ref[0] == len(log["t"])
    cols = ["t", "s_x", "s_y", "s_z", "v_x", "v_y", "v_z", "q_w", "q_x", "q_y", "q_z",
            "omega_x", "omega_y", "omega_z", "f_x", "f_y", "f_z", "rotor_1", "rotor_2", "rotor_3", "rotor_4",
            "cmd_thrust", "cmd_n1", "cmd_n2", "cmd_n3"]
    same([log[c][-1] for c in cols], ref[1:])


def element_args(X):
    """(w, x, y, z, t_x, t_y, t_z) of an SE3 or SO3xR3: what the reference reads."""
    return np.concatenate([X.rotation().quaternion(), X.translation()])


def element_pairs(rng, G):
    """(scale, a, b, A, B) at three rotation scales: elements a, b built by the
    constructor from (w, x, y, z) and a translation, A, B what the reference reads."""
    for scale in (1e-7, 0.4, 2.9):
        qa, qb = SO3.exp(rng.normal(size=3) * scale).quaternion(), SO3.exp(rng.normal(size=3)).quaternion()
        ta, tb = rng.normal(size=3) * 3, rng.normal(size=3)
        yield scale, G.from_quaternion(qa, ta), G.from_quaternion(qb, tb), np.concatenate([qa, ta]), \
            np.concatenate([qb, tb])


def check_cases(cpp, cases, expected):
    for (op, _), got, e in zip(cases, cpp.run(cases), expected):
        assert not isinstance(got, str), f"{op}: C++ threw {got}"
        same(e, got)


@pytest.mark.parametrize("G, g", [(SE3, "se3"), (SO3xR3, "so3xr3")])
def test_se3_and_so3xr3_group_operations_bit_for_bit(cpp, rng, G, g):
    cases, expected = [], []
    for scale, a, b, A, B in element_pairs(rng, G):
        ta, tb = A[4:], B[4:]
        cases.append((f"{g}_from_quaternion", A))
        expected.append(element_args(a))
        cases.append((f"{g}_compose", np.concatenate([A, B])))
        expected.append(element_args(a.compose(b)))
        if G is SE3:  # SO3xR3 has no action in the library (a configuration, not a transform)
            v = rng.normal(size=3)
            cases.append((f"{g}_act", np.concatenate([A, v])))
            expected.append(a.act(v))
        cases.append((f"{g}_inverse", A))
        expected.append(element_args(a.inverse()))
        d = rng.normal(size=6) * scale
        cases.append((f"{g}_plus", np.concatenate([A, d])))
        expected.append(element_args(a.plus(d)))
        cases.append((f"{g}_minus", np.concatenate([A, B])))
        expected.append(a.minus(b))
        t = rng.uniform()
        cases.append((f"{g}_interpolate", np.concatenate([A, B, [t]])))
        expected.append(element_args(G.interpolate(a, b, t)))
        axis, angle = rng.normal(size=3), rng.uniform(-4, 4)
        cases.append((f"{g}_from_axis_angle", np.concatenate([axis, [angle], ta])))
        expected.append(element_args(G.from_axis_angle(axis, angle, ta)))
        ypr = rng.uniform(-1.5, 1.5, size=3)
        cases.append((f"{g}_ypr", np.concatenate([ypr, tb])))
        expected.append(element_args(G.from_yaw_pitch_roll(*ypr, tb)))
    for (op, _), got, e in zip(cases, cpp.run(cases), expected):
        assert not isinstance(got, str), f"{op}: C++ threw {got}"
        same(e, got)


METHODS = [m["name"] for m in liedyn.integrators()]


@pytest.mark.parametrize("problem", [0, 1])
@pytest.mark.parametrize("method", METHODS)
def test_every_registry_method_on_the_builtin_problems_bit_for_bit(cpp, method, problem):
    system = (liedyn.FreeRigidBody if problem == 0 else liedyn.HeavyTop)
    R0, Pi0 = system.reference_state()
    info = liedyn.method_info(method)
    # adaptive: the first step automatic, atol = rtol = 1e-8; fixed: h = 0.01
    h, tol = (0.0, 1e-8) if info["adaptive"] else (0.01, 1e-9)
    times = [0.0, 0.25, 0.9, 2.0]
    out = liedyn.integrate(system.reference(), method, R0, Pi0, times, h, atol=tol, rtol=tol)
    ref = cpp.one("integrate", problem, METHODS.index(method), tol, h, *times)
    assert not isinstance(ref, str), f"C++ threw {ref}"
    same(np.column_stack([out["q"], out["x"]]), ref)


def log_rows(log):
    """Every row, every column in log_columns() order: what the reference prints."""
    return np.column_stack([log[c] for c in liedyn.quad.log_columns()])


def check_log(log, ref):
    assert not isinstance(ref, str), f"C++ threw {ref}"
    assert ref[0] == len(log["t"])
    same(log_rows(log), ref[1:])


# LQR-controlled (hover, step) and open-loop (schedule) scenarios of the
# registry, by quad.fly, against `liedyn simulate`'s flight (compare::fly)
@pytest.mark.parametrize("scenario", ["hover", "step", "square-open-loop", "take-off-forward"])
@pytest.mark.parametrize("method", ["rkmk4", "cf4", "rkmk-dp45"])
def test_scenario_flights_bit_for_bit(cpp, scenario, method):
    pytest.importorskip("liedyn.compare")
    names = [s["name"] for s in liedyn.quad.scenarios()]
    T, h = 3.0, 2e-3
    fly = lambda: liedyn.quad.fly({"scenario": scenario, "T": T, "h": h, "log_dt": 0.01, "method": method})
    ref = cpp.one("quad_scenario", names.index(scenario), METHODS.index(method), T, h, 100.0)
    log = fly()
    check_log(log, ref)
    if scenario in ("hover", "step"):
        assert liedyn.quad.scenarios()[names.index(scenario)]["controller"] == "lqr"
    else:
        assert np.max(np.abs(log["s_x"] - log["s_x"][0])) > 1e-3  # the pattern moves the vehicle


@pytest.mark.parametrize("method", ["rkmk4", "lgvi", "rkmk-dp45"])
def test_lqr_flight_bit_for_bit(cpp, method):
    T, h, log_dt = 3.0, 2e-3, 0.01
    p = liedyn.quad.preset("hummingbird")
    step = liedyn.quad.step([0.0, 0.0, 1.0], [1.0, 0.0, 1.5], 1.0)
    start = (SO3xR3(SO3(), [0.0, 0.0, 1.0]), np.zeros(6))
    log = liedyn.quad.simulate(p, "lqr", step, T=T, h=h, log_dt=log_dt, method=method, start=start)
    check_log(log, cpp.one("quad_lqr_step", METHODS.index(method), T, h, log_dt))
    assert log["s_x"][-1] > 0.5  # it follows the step


@pytest.mark.parametrize("method", ["rkmk4", "rkmk-dp45"])
def test_open_loop_schedule_bit_for_bit(cpp, method):
    pytest.importorskip("liedyn.compare")
    p = liedyn.quad.preset("hummingbird")
    schedule = liedyn.quad.square_pattern(p, 2.0, 0.1)
    start = (SO3xR3(SO3(), [0.0, 0.0, 1.0]), np.zeros(6))
    fly = lambda: liedyn.quad.simulate_open_loop(schedule, start=start, h=2e-3, log_dt=0.01, method=method)
    ref = cpp.one("quad_open_loop", METHODS.index(method), 2.0, 0.1, 2e-3, 0.01)
    check_log(fly(), ref)


def test_so3_algebra_jacobians_and_left_operations_bit_for_bit(cpp, rng):
    # hat/vee, the left Jacobians, ad/bracket, lplus/lminus, rminus with its
    # Jacobians and the adjoint (issue 12: every binding to the last bit)
    cases, expected = [], []
    for scale in (1e-9, 1e-4, 0.5, 2.0, 3.1):
        w, v = rng.normal(size=3) * scale, rng.normal(size=3)
        qa, qb = SO3.exp(w).quaternion(), SO3.exp(rng.normal(size=3)).quaternion()
        a, b = SO3.from_quaternion(qa), SO3.from_quaternion(qb)
        W = rng.normal(size=(3, 3))
        cases += [("so3_hat", w), ("so3_vee", W.ravel()), ("so3_jr", w), ("so3_jl", w), ("so3_jl_inv", w),
                  ("so3_ad", w), ("so3_bracket", np.concatenate([w, v])), ("so3_lplus", np.concatenate([qa, v])),
                  ("so3_lminus", np.concatenate([qa, qb])), ("so3_rminus_j", np.concatenate([qa, qb])),
                  ("so3_adjoint", qa)]
        out, Jy, Jx = a.rminus(b, jacobians=True)
        expected += [SO3.hat(w), SO3.vee(W), SO3.right_jacobian(w), SO3.left_jacobian(w),
                     SO3.left_jacobian_inverse(w), SO3.ad(w), SO3.bracket(w, v), a.lplus(v).quaternion(),
                     a.lminus(b), np.concatenate([out, Jy.ravel(), Jx.ravel()]), a.adjoint()]
    check_cases(cpp, cases, expected)


@pytest.mark.parametrize("G, g", [(SE3, "se3"), (SO3xR3, "so3xr3")])
def test_product_group_jacobians_bit_for_bit(cpp, rng, G, g):
    cases, expected = [], []
    for _, a, b, A, B in element_pairs(rng, G):
        ab, Ja, Jb = a.compose(b, jacobians=True)
        cases.append((f"{g}_compose_j", np.concatenate([A, B])))
        expected.append(np.concatenate([element_args(ab), Ja.ravel(), Jb.ravel()]))
        inv, J = a.inverse(jacobian=True)
        cases.append((f"{g}_inverse_j", A))
        expected.append(np.concatenate([element_args(inv), J.ravel()]))
        cases.append((f"{g}_adjoint", A))
        expected.append(a.adjoint())
        if G is SE3:
            p = rng.normal(size=3)
            out, JX, Jp = a.act(p, jacobians=True)
            cases.append((f"{g}_act_j", np.concatenate([A, p])))
            expected.append(np.concatenate([out, JX.ravel(), Jp.ravel()]))
    check_cases(cpp, cases, expected)


def test_wind_trajectories_and_lqr_gain_bit_for_bit(cpp, rng):
    quad = liedyn.quad
    cases, expected = [], []
    for seed, t in ((1, 0.0), (7, 3.7), (2 ** 40 + 3, 123.25)):
        mean, rms = rng.normal(size=3), float(rng.uniform(0, 2))
        cases.append(("wind_at", np.concatenate([mean, [rms, float(seed), t]])))
        expected.append(quad.Wind(mean, rms, seed).at(t))
    c = rng.normal(size=3)
    makers = (quad.circle, quad.figure_eight, quad.square_waypoints)
    for kind, make in enumerate(makers):
        for t in (0.0, 1.3, 17.9):
            size, rate = 1.5, 0.7 if kind < 2 else 2.5
            cases.append(("trajectory", np.concatenate([[kind], c, [size, rate, t]])))
            r = make(c, size, rate)(t)
            expected.append(np.concatenate([r["s"], r["v"], r["a"], [r["yaw"]]]))
    presets = quad.presets()
    for k, name in enumerate(presets):
        for yaw in (0.0, 0.6):
            cases.append(("lqr_gain", [k, yaw]))
            expected.append(quad.LqrController.bryson(quad.preset(name), yaw).gain)
    check_cases(cpp, cases, expected)


def log_values(log):
    """The log as the reference prints it: rows, then every column row by row."""
    cols = liedyn.quad.log_columns()
    return np.concatenate([[len(log["t"])], np.column_stack([log[c] for c in cols]).ravel()])


@pytest.mark.parametrize("scenario", ["circle", "take-off-forward"])
def test_measured_flights_bit_for_bit(cpp, scenario):
    # measure() on a log, and quad.fly with the realistic sensors, against
    # compare::fly + quad::measure called from C++ (the biases too)
    pytest.importorskip("liedyn.compare")
    quad = liedyn.quad
    names = [s["name"] for s in quad.scenarios()]
    T, h, seed = 1.5, 1e-3, 11
    ref = cpp.one("quad_measured", names.index(scenario), T, h, seed)
    assert not isinstance(ref, str), ref
    flown = quad.fly({"scenario": scenario, "T": T, "h": h, "sensors": "realistic", "sensor_seed": seed})
    same(log_values(flown), ref[:-6])
    truth = liedyn.compare.fly(scenario, "hummingbird", duration=T, h=h)
    measured, biases = quad.measure(truth, quad.realistic_sensors(seed), return_biases=True)
    same(log_values(measured), ref[:-6])
    same(np.concatenate([biases["gyro"], biases["accel"]]), ref[-6:])
