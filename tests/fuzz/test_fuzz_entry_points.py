"""Property-based fuzzing of the public entry points (bounded: 200 examples each, 40 for the
no-loss runs, a per-case time limit; the whole file runs in well under a minute): every call
either succeeds with finite results or raises a softloco error naming the field; never another
exception, never NaN, never a hang, never lost data. The session prints the counts.

Numbers are drawn with NaN, inf, bools, strings, None and wrong shapes; finite magnitudes stay
below 1e6 (the dynamics of finite inputs beyond are out of scope here), and integration
settings stay where a run ends in well under a second.
"""

import functools
import re
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import softloco
import softloco.cli
import softloco.integrate.runner
from softloco import SoftlocoError
from softloco.scenarios.floating_chain import floating_chain_model
from tests.fuzz.conftest import OUTCOMES

#: per-case time limit, s
LIMIT = 5.0
FAST = settings(max_examples=200, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
MODEL = floating_chain_model(links=2)
URDF = (Path(__file__).resolve().parents[1] / "data" / "arm3.urdf").read_text()

finite = st.floats(-1e6, 1e6, allow_nan=False)
special = st.sampled_from([np.nan, np.inf, -np.inf, True, False, "1", None, [], -1.0, 0.0])
scalars = st.one_of(finite, special)


def mostly(valid, garbage):
    """``valid`` about nine times in ten, else ``garbage``."""
    return st.tuples(st.integers(0, 9), valid, garbage).map(lambda t: t[2] if t[0] == 4 else t[1])


def arrays(shape, valid=None):
    """Arrays of ``shape`` of ``valid`` entries (default: floats in [-10, 10]), or (about one
    time in ten) a wrong shape, a special entry or no array at all."""
    valid = st.floats(-10.0, 10.0) if valid is None else valid
    size = int(np.prod(shape))
    good = st.lists(valid, min_size=size, max_size=size).map(lambda v: np.reshape(v, shape))
    wrong = st.sampled_from([(), (1,), (shape[0] + 1,) + shape[1:], (2, 2, 2)])
    poked = st.tuples(good, st.integers(0, size - 1), special).map(
        lambda t: _poke(t[0], t[1], t[2]))
    return mostly(good, st.one_of(poked, wrong.map(np.zeros), special))


def _poke(array, index, value):
    try:
        array.reshape(-1)[index] = value
    except (TypeError, ValueError):
        return value
    return array


def outcome(call, fields, check=None):
    """Run ``call()`` and count it: it returns (then ``check(result)`` must hold: finite
    results) or raises a SoftlocoError whose message names one of ``fields``."""
    OUTCOMES["cases"] += 1
    start = time.perf_counter()
    try:
        result = call()
    except SoftlocoError as error:
        OUTCOMES["clear errors"] += 1
        _timed(start)
        if not any(field in str(error) for field in fields):
            OUTCOMES["other exceptions"] += 1
            pytest.fail(f"the error names none of {fields}: {error}")
        return None
    except Exception:
        OUTCOMES["other exceptions"] += 1
        raise
    _timed(start)
    OUTCOMES["succeeded"] += 1
    if check is not None and not check(result):
        OUTCOMES["silent garbage"] += 1
        pytest.fail(f"non-finite or invalid result: {result!r:.300}")
    return result


def _timed(start):
    if time.perf_counter() - start > LIMIT:
        OUTCOMES["hangs"] += 1
        pytest.fail(f"took more than {LIMIT} s")


def all_finite(*arrays):
    return all(np.all(np.isfinite(np.asarray(a, dtype=float))) for a in arrays)


# --- State and the dynamics functions ---------------------------------------------------------

rotations = st.lists(st.floats(-3.0, 3.0), min_size=6, max_size=6).map(
    lambda v: softloco.spatial.lie.exp_se3(np.asarray(v)))


@FAST
@given(pose=mostly(rotations, arrays((4, 4))), twist=arrays((6,)), q=arrays((MODEL.nq,)),
       dq=arrays((MODEL.nv,)), mutate=mostly(st.just(""), st.sampled_from(["q", "dq", "base_twist"])))
def test_state_and_dynamics(pose, twist, q, dq, mutate):
    fields = ("base_pose", "base_twist", "q", "dq")

    def call():
        state = softloco.State(pose, twist, q, dq)
        if mutate:
            getattr(state, mutate)[0] = np.nan
        return softloco.forward_dynamics(MODEL, state)

    outcome(call, fields, lambda r: all_finite(r.base_acceleration, r.joint_acceleration))


# --- inertias and the builder -----------------------------------------------------------------

def _physical(values):
    """The rotational inertia ``tr(S) I - S`` of a second-moment matrix S (positive definite)."""
    S = np.reshape(values, (3, 3)) @ np.reshape(values, (3, 3)).T + 1e-3 * np.eye(3)
    return np.trace(S) * np.eye(3) - S


inertias = mostly(
    st.lists(st.floats(-1.0, 1.0), min_size=9, max_size=9).map(_physical),
    st.one_of(arrays((3, 3)), st.lists(st.floats(0.0, 10.0), min_size=3, max_size=3).map(np.diag)))


@FAST
@given(mass=mostly(st.floats(1e-3, 1e3), scalars), com=arrays((3,)), inertia=inertias)
def test_rigid_inertia(mass, com, inertia):
    def valid(body):
        moments = np.linalg.eigvalsh(body.rotational_inertia)
        return all_finite(body.matrix()) and moments[0] > 0 and \
            moments[0] + moments[1] >= moments[2] * (1 - 1e-6)

    outcome(lambda: softloco.RigidInertia(mass, com, inertia),
            ("mass", "com", "rotational_inertia"), valid)


names = mostly(st.sampled_from(["base", "b0", "b1", "b2", "b3"]), st.sampled_from(["", 3, None]))
axes = arrays((3,), st.floats(-1.0, 1.0))
joints = mostly(st.one_of(axes.map(lambda axis: ("revolute", axis)),
                          axes.map(lambda axis: ("prismatic", axis)), st.just(("fixed", None))),
                special.map(lambda v: ("garbage", v)))


def _joint(kind, axis):
    return {"revolute": lambda: softloco.RevoluteJoint(axis),
            "prismatic": lambda: softloco.PrismaticJoint(axis),
            "fixed": softloco.FixedJoint, "garbage": lambda: axis}[kind]()


def _add_body(builder, name, parent, kind, axis, inertia, placement):
    return builder.add_body(name, parent, _joint(kind, axis), inertia, placement=placement)


@FAST
@given(calls=st.lists(st.tuples(names, names, joints, mostly(st.one_of(st.none(), rotations),
                                                             arrays((4, 4))),
                                mostly(st.just(True), st.just(False))), max_size=6))
def test_builder_calls(calls):
    """Random add_body calls; each succeeds or names its field, and a failed one changes
    nothing (the model built after it has the bodies of the calls that succeeded)."""
    builder = softloco.ModelBuilder(gravity=(0, 0, -9.81))
    builder.add_base("base", softloco.RigidInertia(1.0, rotational_inertia=np.eye(3)))
    added = ["base"]
    fields = ("name", "parent", "joint", "axis", "placement", "inertia", "joint_name")
    for name, parent, (kind, axis), placement, good_inertia in calls:
        inertia = softloco.RigidInertia(0.1, rotational_inertia=np.eye(3) * 1e-3) \
            if good_inertia else "heavy"
        result = outcome(functools.partial(_add_body, builder, name, parent, kind, axis,
                                           inertia, placement), fields)
        if result is not None:
            added.append(result)
        assert builder.build().body_names == tuple(added)


# --- simulate's keywords ----------------------------------------------------------------------

KEYWORDS = {
    "method": mostly(st.sampled_from(["dop853", "dopri5", "radau", "rk4"]),
                     st.sampled_from(["euler", 3, None])),
    "rtol": mostly(st.floats(1e-10, 0.5), special),
    "atol": mostly(st.floats(1e-12, 1.0), st.one_of(special, arrays((16,), st.floats(1e-9, 1.0)))),
    "dt": mostly(st.floats(1e-3, 0.05), special),
    "adaptive": mostly(st.booleans(), special),
    "max_step": mostly(st.floats(1e-3, 1.0), special),
    "min_step": mostly(st.floats(0.0, 1e-4), special),
    "samples": mostly(st.integers(2, 60), st.one_of(special, st.integers(-3, 1), st.just(10**12))),
    "fixed_base": mostly(st.booleans(), special),
    "max_energy": mostly(st.floats(1e-6, 1e6), special),
    "max_strain": mostly(st.floats(1e-3, 10.0), special),
}


@FAST
@given(duration=mostly(st.floats(0.0, 0.05), special),
       options=st.fixed_dictionaries({}, optional=KEYWORDS))
def test_simulate_keywords(duration, options):
    state = softloco.State(np.eye(4), np.full(6, 0.1), np.zeros(MODEL.nq), np.ones(MODEL.nv))
    fields = ("duration", "diverged", *options)
    if options.get("method") == "rk4" or options.get("adaptive") is False:
        options.setdefault("dt", 0.01)

    def valid(trajectory):
        return trajectory.status == "completed" and all_finite(
            trajectory.base_pose, trajectory.q, trajectory.dq, trajectory.ddq,
            trajectory.kinetic_energy)

    outcome(lambda: softloco.simulate(MODEL, state, duration, **options), fields, valid)


# --- result files -----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def result_bytes(tmp_path_factory):
    path = tmp_path_factory.mktemp("fuzz") / "good.h5"
    softloco.simulate(MODEL, softloco.State.at_rest(MODEL), 0.05, samples=6, output=path)
    return path.read_bytes()


@FAST
@given(flips=st.lists(st.tuples(st.integers(0, 2**31), st.integers(1, 255)), min_size=1,
                      max_size=40),
       cut=st.one_of(st.none(), st.integers(0, 2**31)))
def test_result_file_bytes(result_bytes, tmp_path_factory, flips, cut):
    data = bytearray(result_bytes)
    for position, value in flips:
        data[position % len(data)] ^= value
    path = tmp_path_factory.mktemp("bytes") / "fuzzed.h5"
    path.write_bytes(bytes(data[:cut % len(data)] if cut is not None else data))
    outcome(lambda: softloco.load_result(path), ("fuzzed.h5",),
            lambda t: all_finite(t.time, t.q, t.base_pose) and len(t) <= 6)


@FAST
@given(target=st.sampled_from(["series/q", "series/time", "series/base_pose", "body_names",
                               "metadata", "load_reports/x", "statistics", "series"]),
       replacement=st.one_of(arrays((6, 2)), st.text(max_size=5), st.just(None)))
def test_result_file_structure(result_bytes, tmp_path_factory, target, replacement):
    path = tmp_path_factory.mktemp("structure") / "fuzzed.h5"
    path.write_bytes(result_bytes)
    with h5py.File(path, "r+") as f:
        if target in f:
            del f[target]
        if replacement is not None:
            try:
                f[target] = replacement
            except (TypeError, ValueError):
                pass
    outcome(lambda: softloco.load_result(path), ("fuzzed.h5",),
            lambda t: all_finite(t.time, t.q, t.base_pose))


# --- the command line -------------------------------------------------------------------------

values = mostly(st.sampled_from(["3", "0.01", "0.5", "10", "1e-6"]),
                st.one_of(st.sampled_from(["nan", "inf", "-inf", "1e309", "-1", "0", "abc", "",
                                           "1e-320", "1e6"]), finite.map(repr)))
OPTIONS = {"demo": ["--duration", "--dt"],
           "mav-hovering": ["--duration", "--cycles", "--rtol", "--atol", "--segments"],
           "dead-fish-kvs": ["--duration", "--periods", "--segments", "--gauss-points",
                             "--core-radius", "--phase", "--rtol"]}
LINE = re.compile(r"softloco: error: [^\n]+\n")


@FAST
@given(command=st.sampled_from(list(OPTIONS)), data=st.data())
def test_command_line_numbers(monkeypatch, capsys, command, data):
    """Numeric options: either accepted (the scenario itself, stubbed here, would run) or
    exit code 2 with one line naming the option."""
    for handler in ("_demo", "_run_mav", "_run_fish"):
        monkeypatch.setattr(softloco.cli, handler, lambda args: 0)
    chosen = data.draw(st.lists(st.sampled_from(OPTIONS[command]), min_size=1, max_size=3,
                                unique=True))
    argv = ([command] if command == "demo" else ["run", command]) + [
        f"{option}={data.draw(values)}" for option in chosen]

    def call():
        try:
            code = softloco.cli.main(argv)
        except SystemExit as exit_:
            code = exit_.code
        err = capsys.readouterr().err
        if code != 0:
            assert code == 2 and LINE.fullmatch(err) and "Traceback" not in err, (argv, err)
            raise SoftlocoError(err)
        return code

    outcome(call, chosen)


# --- URDF text --------------------------------------------------------------------------------

NUMBER = re.compile(r'(?<=")-?[0-9][0-9.e-]*(?=[ "])')


@FAST
@given(data=st.data())
def test_urdf_text(data):
    """Numbers of a valid URDF replaced by garbage, elements dropped: a model with finite
    inertias, or a clear error."""
    text = URDF
    spots = [m.span() for m in NUMBER.finditer(text)]
    for start, stop in sorted(data.draw(st.lists(st.sampled_from(spots), max_size=4,
                                                 unique=True)), reverse=True):
        text = text[:start] + data.draw(values) + text[stop:]
    if data.draw(mostly(st.just(False), st.just(True))):
        cut = data.draw(st.integers(0, len(text)))
        text = text[:cut]

    def valid(model):
        return all_finite(model.body_inertia, model.joint_placement, model.joint_basis)

    outcome(lambda: softloco.loads_urdf(text), ("=", "URDF", "urdf", "XML", "xml"), valid)


# --- no data lost -----------------------------------------------------------------------------

class Failing:
    """Drag that raises at its evaluation number ``at`` (never if 0)."""

    def __init__(self, at=0):
        self.at, self.calls = at, 0

    def wrenches(self, t, model, poses, body_twists, q, dq):
        self.calls += 1
        if self.calls == self.at:
            raise RuntimeError("fuzzed failure")
        return -0.05 * body_twists, None


def _chain_run(load, method, output=None, resume=False):
    dt = 0.01 if method == "rk4" else None
    model = floating_chain_model()
    state = softloco.State(np.eye(4), np.full(6, 0.3), np.zeros(model.nq), np.ones(model.nv))
    return softloco.simulate(model, state, 0.3, method=method, rtol=1e-7, samples=31,
                             max_step=0.02, dt=dt, loads=(load,), output=output, resume=resume)


@pytest.fixture(scope="module")
def references():
    return {method: _chain_run(Failing(), method) for method in ("dop853", "radau", "rk4")}


@settings(max_examples=40, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(method=st.sampled_from(["dop853", "radau", "rk4"]), at=st.integers(1, 400))
def test_no_data_lost(references, tmp_path_factory, monkeypatch, method, at):
    """A load failing at a random evaluation: the samples kept are the uninterrupted run's,
    and resuming from the file written gives the uninterrupted run exactly."""
    monkeypatch.setattr(softloco.integrate.runner, "CHUNK_SECONDS", 1e-6)
    path = tmp_path_factory.mktemp("lost") / "run.h5"
    reference = references[method]
    OUTCOMES["cases"] += 1
    try:
        kept = _chain_run(Failing(at), method, path).__len__()
    except RuntimeError as error:
        kept = len(error.trajectory)
        assert np.array_equal(error.trajectory.q, reference.q[:kept])
    resumed = _chain_run(Failing(), method, path, resume=True) if kept < len(reference) \
        else softloco.load_result(path)
    same = all(np.array_equal(getattr(resumed, name), getattr(reference, name))
               for name in ("time", "base_pose", "q", "dq", "ddq", "body_wrench"))
    OUTCOMES["succeeded" if same else "data lost"] += 1
    assert same


# --- model files ------------------------------------------------------------------------------

MODEL_FILE = (Path(softloco.__file__).parent / "scenarios" / "mav-hovering.toml").read_text()
#: a TOML value (after '=' or in an array) and a key (at a line's start)
TOML_VALUE = re.compile(r"(?<=[=\[,] )[^,\]\[{}\n#]+?(?=[,\]}\n ])")
TOML_KEY = re.compile(r"^\w+(?= =)", re.M)
toml_values = st.sampled_from(["nan", "inf", "-1.0", "0", "1e6", '"x"', "true", "[]", "{}",
                               "[1, 2]", '{ kind = "FixedJoint" }', '"body"', '"torsion"'])


@FAST
@given(data=st.data())
def test_model_file_text(data):
    """Values and keys of the shipped MAV file replaced by garbage, the text cut: a model with
    finite arrays, or a clear error naming the file."""
    text = MODEL_FILE
    spots = [(m.span(), toml_values) for m in TOML_VALUE.finditer(text)]
    spots += [(m.span(), st.sampled_from(["mas", "parent", "kind", "joint", "x"]))
              for m in TOML_KEY.finditer(text)]
    for (start, stop), replacement in sorted(
            data.draw(st.lists(st.sampled_from(spots), max_size=3, unique=True)), reverse=True):
        text = text[:start] + data.draw(replacement) + text[stop:]
    if data.draw(mostly(st.just(False), st.just(True))):
        text = text[:data.draw(st.integers(0, len(text)))]

    def valid(spec):
        return all_finite(spec.model.body_inertia, spec.model.joint_placement,
                          spec.initial_state.base_pose) and spec.duration > 0

    from softloco.io.modelfile import loads_model_file

    outcome(lambda: loads_model_file(text, "robot.toml"), ("robot.toml",), valid)
