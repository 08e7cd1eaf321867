"""Bad scalar fields, non-finite numbers and lossy dtypes are rejected with an
error that names the argument (issue 12: "errors map to ValueError with the
message"; the common rules: NaN gets a clear error, never silent garbage)."""

import math
import pickle

import numpy as np
import pytest

import liedyn
from liedyn import SE3, SO3, SO3xR3, quad

NAN = float("nan")
INF = float("inf")


# ------------------------------------------------ wrongly typed scalar fields

@pytest.mark.parametrize("call, exc, text", [
    (lambda: quad.preset("hummingbird").replace(mass="x"), TypeError,
     r"VehicleParams.replace: mass: expected a real number, got str"),
    (lambda: quad.preset("hummingbird").replace(k2=None), TypeError,
     r"VehicleParams.replace: k2: expected a real number, got NoneType"),
    (lambda: quad.preset("hummingbird").replace(gravity=1j), TypeError,
     r"VehicleParams.replace: gravity: expected a real number, got complex"),
    (lambda: quad.preset("hummingbird").replace(name=3), TypeError,
     r"VehicleParams.replace: name: expected a str, got int"),
    (lambda: quad.preset("hummingbird").replace(mass=NAN), ValueError,
     r"VehicleParams.replace: mass = nan: expected a finite number"),
    (lambda: quad.SensorModel(gyro_sigma="a"), TypeError,
     r"SensorModel: gyro_sigma: expected a real number, got str"),
    (lambda: quad.SensorModel(seed=-1), ValueError, r"SensorModel: seed = -1: expected an integer >= 0"),
    (lambda: quad.SensorModel(seed=2 ** 64), ValueError, r"SensorModel: seed = \d+: expected an integer < 2\*\*64"),
    (lambda: quad.SensorModel(seed=1.5), TypeError, r"SensorModel: seed: expected an integer >= 0, got float"),
    (lambda: quad.fly({"params": {"mass": "heavy"}}), TypeError,
     r"VehicleParams.replace: mass: expected a real number, got str"),
    (lambda: quad.fly({"sensors": {"accel_sigma": "big"}}), TypeError,
     r"SensorModel: accel_sigma: expected a real number, got str"),
])
def test_wrongly_typed_fields_name_the_field(call, exc, text):
    with pytest.raises(exc, match=text):
        call()


def test_well_typed_fields_still_work():
    p = quad.preset("hummingbird")
    assert p.replace(mass=np.float32(0.75)).mass == np.float32(0.75)
    assert p.replace(mass=1).mass == 1.0
    assert quad.SensorModel(seed=np.uint64(7), gyro_sigma=np.float64(0.01)).seed == 7
    assert quad.SensorModel(seed=2 ** 64 - 1).seed == 2 ** 64 - 1


# ---------------------------------------------------------- NaN and inf

_ROT = SO3.exp([0.1, 0.2, 0.3])


@pytest.mark.parametrize("call, text", [
    (lambda: SO3.exp([NAN, 0, 0]), r"SO3.exp: u: element 0 is nan; expected finite values"),
    (lambda: SE3.exp([0, 0, 0, 0, INF, 0]), r"SE3.exp: u: element 4 is inf"),
    (lambda: SO3.exp_many(np.array([[0.1, 0, 0], [0, NAN, 0]])), r"SO3.exp_many: w: row 1 has nan"),
    (lambda: SO3.log_many(np.array([[1.0, 0, 0, 0], [NAN, 0, 0, 0]])), r"SO3.log_many: row 1: SO3::fromQuaternion"),
    (lambda: SO3.rplus_many(np.array([[1.0, 0, 0, 0]]), np.array([[0, NAN, 0]])), r"SO3.rplus_many: d: row 0 has nan"),
    (lambda: SO3.act_many(_ROT, np.array([[1.0, 2, 3], [-INF, 0, 0]])), r"SO3.act_many: v: row 1 has -inf"),
    (lambda: SO3.interpolate(SO3(), _ROT, NAN), r"SO3.interpolate: t = nan: expected a finite number"),
    (lambda: SE3.interpolate(SE3(), SE3(), INF), r"SE3.interpolate: t = inf"),
    (lambda: SO3xR3.interpolate(SO3xR3(), SO3xR3(), NAN), r"SO3xR3.interpolate: t = nan"),
    (lambda: SO3.from_quaternion([1, 0, 0, 0], tolerance=NAN), r"SO3.from_quaternion: tolerance = nan"),
    (lambda: SO3.from_matrix(np.eye(3), tolerance=-1), r"SO3.from_matrix: tolerance = -1: expected a finite number >= 0"),
    (lambda: SE3.from_quaternion([1, 0, 0, 0], [0, 0, 0], tolerance=-1), r"SE3.from_quaternion: tolerance = -1"),
    (lambda: SO3.log_many(np.array([[1.0, 0, 0, 0]]), tolerance=NAN), r"SO3.log_many: tolerance = nan"),
    (lambda: _ROT.is_approx(SO3(), tol=NAN), r"SO3.is_approx: tol = nan"),
    (lambda: _ROT.plus([0, NAN, 0]), r"SO3.plus: d: element 1 is nan"),
    (lambda: quad.hover([NAN, 0, 1]), r"hover: point: element 0 is nan"),
    (lambda: quad.hover([0, 0, 1], yaw=INF), r"hover: yaw = inf"),
    (lambda: quad.hover([0, 0, 1])(NAN), r"Trajectory: t = nan"),
    (lambda: quad.Wind([0, 0, 0]).at(NAN), r"Wind.at: t = nan"),
    (lambda: quad.Wind([NAN, 0, 0]), r"Wind: mean must be finite"),
    (lambda: SO3.act(_ROT, [0, 0, NAN]), r"SO3.act: v: element 2 is nan"),
    (lambda: SO3.hat([INF, 0, 0]), r"SO3.hat: w: element 0 is inf"),
])
def test_non_finite_numbers_are_rejected_naming_the_argument(call, text):
    with pytest.raises(ValueError, match=text):
        call()


# ----------------------------------------------------------------- dtypes

def test_longdouble_is_rejected_float16_and_float32_widen_exactly():
    w = np.array([0.1, 0.2, 0.3])
    if np.finfo(np.longdouble).nmant > np.finfo(np.float64).nmant:  # x86-64: 80-bit extended
        with pytest.raises(TypeError, match=r"SO3.exp: u: got dtype float128, which float64 cannot hold exactly"):
            SO3.exp(w.astype(np.longdouble))
    for dt in (np.float16, np.float32):
        low = w.astype(dt)
        assert SO3.exp(low).is_approx(SO3.exp(low.astype(np.float64)), 0.0)


# ------------------------------------------------- Python-side errors

@pytest.mark.parametrize("call, text", [
    (lambda: quad.simulate("hummingbird", controller="pid", T=0.1), r"unknown controller 'pid'"),
    (lambda: quad.fly({"altitude": 3}), r"fly: unknown key 'altitude'"),
    (lambda: quad.fly({"sensors": "perfect"}), r"fly: unknown sensors 'perfect'"),
    (lambda: liedyn.ensemble(quad.fly, [{}], client=object(), chunk_size=0), r"chunk_size must be >= 1"),
])
def test_python_side_errors_are_invalid_argument(call, text):
    with pytest.raises(liedyn.InvalidArgument, match=text):
        call()


# ----------------------------------------------------------------- pickle

def test_pickle_checks_the_quaternion():
    # a pickle is data from outside: a corrupted quaternion is a ValueError,
    # not a non-rotation restored unchecked
    for G, state in ((SO3, (np.array([2.0, 0, 0, 0]),)),
                     (SE3, (np.array([NAN, 0, 0, 0]), np.zeros(3))),
                     (SO3xR3, (np.array([0.5, 0, 0, 0]), np.zeros(3)))):
        X = G.__new__(G)
        with pytest.raises(ValueError, match="pickle"):
            X.__setstate__(state)
    # a valid one restores the stored bits exactly
    R = SO3.exp([1e-3, 2.0, -0.5])
    assert np.array_equal(pickle.loads(pickle.dumps(R)).quaternion(), R.quaternion())
    assert not math.isnan(R.quaternion()[0])
