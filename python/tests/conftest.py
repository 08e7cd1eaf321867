"""Shared fixtures: the C++ reference binary (liedyn_py_reference), run by ctest
with LIEDYN_PY_REFERENCE set; by hand, tests that need it are skipped."""

import os
import subprocess

import pytest


def hexes(values):
    return " ".join(float(v).hex() for v in values)


class Reference:
    """Sends operations to the C++ helper and parses its hexadecimal floats."""

    def __init__(self, path):
        self.path = path

    def run(self, lines):
        text = "\n".join(f"{op} {hexes(args)}" for op, args in lines) + "\n"
        done = subprocess.run([self.path], input=text, capture_output=True, text=True, check=True)
        out = []
        for line in done.stdout.splitlines():
            if line.startswith("error "):
                out.append(line[len("error "):])
            else:
                out.append([float.fromhex(w) for w in line.split()])
        assert len(out) == len(lines), done.stdout
        return out

    def one(self, op, *args):
        return self.run([(op, args)])[0]


@pytest.fixture(scope="session")
def cpp():
    path = os.environ.get("LIEDYN_PY_REFERENCE")
    if not path:
        pytest.skip("LIEDYN_PY_REFERENCE is not set (ctest sets it to the liedyn_py_reference binary)")
    assert os.path.exists(path), f"LIEDYN_PY_REFERENCE={path} does not exist"
    return Reference(path)


def reference_output(*args):
    """stdout of the C++ reference in one of its file-based modes
    (liedyn_py_reference ident|compare ...); skips when it is not set."""
    path = os.environ.get("LIEDYN_PY_REFERENCE")
    if not path:
        pytest.skip("LIEDYN_PY_REFERENCE is not set (ctest sets it)")
    done = subprocess.run([path, *map(str, args)], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    return done.stdout


@pytest.fixture
def distributed():
    """dask.distributed, or a skip when run by hand without it; under ctest
    (which sets LIEDYN_PY_REFERENCE) a missing package is a failure: a Dask
    test must not pass by skipping in CI."""
    if os.environ.get("LIEDYN_PY_REFERENCE"):
        try:
            import distributed as module
        except ImportError as e:  # pragma: no cover - the failure path
            pytest.fail(f"dask.distributed is needed under ctest (python3-distributed): {e}")
        return module
    return pytest.importorskip("distributed")
