"""No silent garbage at the public entry points: non-finite or mutated inputs, loads writing
into their inputs, non-bool flags, impossible inertias, malformed result files and requests
beyond the memory limit all raise an error naming the field."""

import time

import h5py
import numpy as np
import pytest

import softloco
from softloco.scenarios.floating_chain import floating_chain_model
from tests.unit.expect import expect


@pytest.fixture(scope="module")
def model():
    return floating_chain_model()


def state(model):
    return softloco.State(np.eye(4), np.ones(6) * 0.3, np.zeros(model.nq), np.ones(model.nv))


def run(model, initial=None, **options):
    options = {"samples": 11, **options}
    return softloco.simulate(model, initial or state(model), 0.1, **options)


@pytest.mark.parametrize("name, index", [("q", 2), ("dq", 0), ("base_twist", 5), ("base_pose", 3)])
def test_a_nan_written_into_a_state_after_construction_is_refused(model, name, index):
    bad = state(model)
    getattr(bad, name).reshape(-1)[index] = np.nan
    expect(softloco.StateError, lambda: softloco.forward_dynamics(model, bad), f"{name} = ",
           "finite")
    expect(softloco.StateError, lambda: run(model, bad), f"{name} = ", "finite")


def test_the_finiteness_check_is_cheap(model):
    """The check of a State at each dynamics call costs a few microseconds."""
    good = state(model)
    calls = 2000
    start = time.perf_counter()
    for _ in range(calls):
        good.check_finite()
    assert (time.perf_counter() - start) / calls < 2e-5


class Writer:
    """A load that writes into its (documented read-only) input ``q``."""

    def wrenches(self, t, model, poses, body_twists, q, dq):
        q[0] = 1.0
        return None, None


class Returns:
    def __init__(self, value):
        self.value = value

    def wrenches(self, t, model, poses, body_twists, q, dq):
        return self.value


def test_a_load_cannot_write_into_its_inputs(model):
    with pytest.raises(ValueError, match="read-only") as info:
        run(model, loads=[Writer()])
    assert info.value.trajectory.status == "diverged"


@pytest.mark.parametrize("value", [None, 3.0, (None,), (None, None, None, None, None)])
def test_a_load_returning_garbage_is_named(model, value):
    expect(softloco.StateError, lambda: run(model, loads=[Returns(value)]),
           "wrenches() of load Returns", "tuple of 2 to 4")


@pytest.mark.parametrize("field, value", [("fixed_base", "no"), ("fixed_base", 0),
                                          ("adaptive", "yes"), ("resume", 1)])
def test_flags_must_be_bools(model, field, value):
    expect(softloco.SoftlocoError, lambda: run(model, **{field: value}), f"{field} = ",
           "True or False")


@pytest.mark.parametrize("rtol", [1.0, 5.0, 1e-14])
def test_rtol_must_be_meaningful(model, rtol):
    expect(softloco.StateError, lambda: run(model, rtol=rtol), "rtol = ")


def test_a_samples_count_beyond_the_memory_limit_is_refused_before_allocating(model):
    start = time.perf_counter()
    expect(softloco.StateError, lambda: run(model, samples=10**10), "samples = 10000000000",
           "GiB", "MEMORY_LIMIT")
    expect(softloco.StateError, lambda: run(model, samples=True), "samples = True")
    assert time.perf_counter() - start < 1.0


@pytest.mark.parametrize("moments", [(1.0, 1.0, 3.0), (0.1, 0.2, 0.5)])
def test_inertias_must_satisfy_the_triangle_inequality(moments):
    expect(softloco.ModelError, lambda: softloco.RigidInertia(1.0, rotational_inertia=np.diag(
        moments)), "rotational_inertia = ", "triangle inequality")


def test_a_thin_plate_and_a_rotated_inertia_are_accepted():
    plate = softloco.RigidInertia(1.0, rotational_inertia=np.diag([1.0, 2.0, 3.0 * (1 + 1e-9)]))
    assert plate.mass == 1.0
    rotation = np.linalg.qr(np.random.default_rng(0).normal(size=(3, 3)))[0]
    softloco.RigidInertia(2.0, rotational_inertia=rotation @ np.diag([1.0, 2.0, 2.5]) @ rotation.T)


@pytest.mark.parametrize("mass", [True, "1", np.nan, -1.0, 0.0])
def test_a_mass_must_be_a_positive_number(mass):
    expect(softloco.ModelError, lambda: softloco.RigidInertia(mass, rotational_inertia=np.eye(3)),
           "mass = ")


@pytest.fixture(scope="module")
def result(model, tmp_path_factory):
    path = tmp_path_factory.mktemp("results") / "good.h5"
    run(model, output=path)
    return path


def tampered(result, tmp_path, change):
    path = tmp_path / "bad.h5"
    path.write_bytes(result.read_bytes())
    with h5py.File(path, "r+") as f:
        change(f)
    return path


def _replace(f, name, data):
    del f[name]
    f[name] = data


BAD_FILES = {
    "q of the wrong shape": (lambda f: _replace(f, "series/q", np.zeros((11, 3))), "'q'"),
    "no series": (lambda f: f.__delitem__("series"), "'series'"),
    "strings as q": (lambda f: _replace(f, "series/q", np.full((11, 8), b"x")), "dtype"),
    "an external link": (lambda f: f.__setitem__("series/extra", h5py.ExternalLink(
        "/etc/passwd", "/x")), "ExternalLink"),
    "a soft link": (lambda f: f.__setitem__("load_reports/x", h5py.SoftLink("/series/q")),
                    "SoftLink"),
    "a 12 GB dataset": (lambda f: (f["load_reports"].create_dataset(
        "huge", shape=(11, 2**27), dtype=float, chunks=(1, 1024))), "GiB"),
    "bad metadata": (lambda f: _replace(f, "metadata", "{not json"), "corrupt"),
    "no statistics": (lambda f: f.__delitem__("statistics"), "'statistics'"),
    "another version": (lambda f: f.attrs.__setitem__("format_version", 7), "version"),
}


@pytest.mark.parametrize("case", list(BAD_FILES))
def test_load_result_refuses_a_malformed_file_naming_it(result, tmp_path, case):
    change, fragment = BAD_FILES[case]
    path = tampered(result, tmp_path, change)
    start = time.perf_counter()
    expect(softloco.SoftlocoError, lambda: softloco.load_result(path), "bad.h5", fragment)
    assert time.perf_counter() - start < 2.0


def test_load_result_names_a_file_with_flipped_bytes(result, tmp_path):
    data = bytearray(result.read_bytes())
    rng = np.random.default_rng(1)
    for seed in range(20):
        corrupt = bytearray(data)
        for position in rng.integers(0, len(data), 16):
            corrupt[position] ^= 0xFF
        path = tmp_path / f"flipped{seed}.h5"
        path.write_bytes(bytes(corrupt))
        try:
            back = softloco.load_result(path)
        except softloco.SoftlocoError as error:
            assert path.name in str(error)
        else:
            assert len(back) == 11


def test_resume_refuses_a_checkpoint_of_the_wrong_shape(model, result, tmp_path):
    path = tampered(result, tmp_path, lambda f: _replace(f, "checkpoint/y", np.zeros(3)))
    expect(softloco.SoftlocoError, lambda: run(model, output=path, resume=True), "'y'",
           "shape")


@pytest.mark.parametrize("value", [None, "1", (1.0, 2.0)])
def test_user_laws_returning_garbage_are_named(model, value):
    from softloco.integrate import UserMotion, UserTorque

    expect(softloco.StateError, lambda: run(model, torques={"left0": UserTorque(
        lambda t, q, dq, pose, twist: value)}), "UserTorque function", "a number")
    expect(softloco.StateError, lambda: run(model, motions={"left0": UserMotion(
        lambda t: value)}), "UserMotion function", "three numbers")
