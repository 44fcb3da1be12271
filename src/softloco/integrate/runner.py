"""``softloco.simulate``: run a model from an initial state and return a Trajectory."""

import hashlib
import json
import math
import signal
import sys
import threading
import time

import numpy as np

from softloco.dynamics.kinematics import body_motion
from softloco.dynamics.points import new_point_motion
from softloco.dynamics.workspace import Workspace
from softloco.errors import (
    FlowDomainError,
    OutputError,
    SingularInertiaError,
    SoftlocoError,
    StateError,
    field_error,
)
from softloco.integrate.carry import (
    C_DETAIL,
    C_NFEV,
    C_NJEV,
    C_NLU,
    C_REJECTED,
    C_SAMPLE,
    C_STATUS,
    C_STEPS,
    S_TIME,
    S_VALUE,
    STATUS_ENERGY,
    STATUS_FINISHED,
    STATUS_NONFINITE,
    STATUS_RUNNING,
    STATUS_STEP_SIZE,
    STATUS_STRAIN,
    new_carry,
    new_workspace,
)
from softloco.integrate.driver import Records, Samples, Settings, advance, new_records
from softloco.integrate.laws import compile_laws, coordinate_names
from softloco.integrate.system import (
    Q_START,
    PythonInputs,
    RunSystem,
    state_size,
)
from softloco.integrate.tableaus import FIXED_STEP, METHOD_RADAU, METHODS, ORDERS, tableau
from softloco.integrate.trajectory import Statistics, Trajectory
from softloco.io.results import check_output, write_checkpoint
from softloco.loads.points import compile_point_loads, flow_domain_error, new_point_scratch
from softloco.model.data import model_arrays
from softloco.model.model import Model
from softloco.state import State, check_state_for
from softloco.validation import as_flag, as_number, check_allocation

#: wall time a chunk of steps aims at between two returns to Python (progress, Ctrl-C), s
CHUNK_SECONDS = 0.1


class DivergenceError(SoftlocoError):
    """A run diverged (non-finite state, step size underflow, energy or strain limit).

    Attributes: ``time`` (s) of the last accepted step, ``quantity`` (what blew up),
    ``trajectory`` (the samples computed before, a :class:`Trajectory` with status
    "diverged").
    """

    def __init__(self, message, time, quantity, trajectory):
        super().__init__(message)
        self.time, self.quantity, self.trajectory = time, quantity, trajectory


def _positive(value, field, allow_inf=False):
    return as_number(value, field, StateError, minimum=0.0, allow_inf=allow_inf)


def _sample_times(duration, samples, sample_times, bytes_per_sample):
    """The (ns,) output times, s; refuses a count whose records (``bytes_per_sample`` each)
    would exceed the memory limit, before allocating."""
    if sample_times is None:
        if not isinstance(samples, int | np.integer) or isinstance(samples, bool) or samples < 2:
            raise field_error(StateError, "samples", samples, "must be an integer >= 2")
        check_allocation(int(samples) * bytes_per_sample, "samples", samples)
        return np.linspace(0.0, duration, int(samples))
    check_allocation(np.size(sample_times) * bytes_per_sample, "sample_times",
                     f"{np.size(sample_times)} times")
    times = np.asarray(sample_times, dtype=float)
    if times.ndim != 1 or times.size == 0 or not np.all(np.isfinite(times)) \
            or np.any(np.diff(times) < 0) or times[0] < 0.0 or times[-1] > duration:
        raise field_error(StateError, "sample_times", sample_times,
                          f"must be a sorted 1-D array of times in [0, duration = {duration}]")
    return times


def _bytes_per_sample(model):
    """Memory (bytes) of one sample: its time, base pose, state vector and records."""
    n = Q_START + model.nq + model.nv
    return 8 * (1 + 16 + n + 6 + model.nq + 3 * model.nv + 6 * model.nb + 6 + 3)


def _atol(atol, n):
    array = np.broadcast_to(np.asarray(atol, dtype=float), (n,)).copy() \
        if np.ndim(atol) == 0 or np.shape(atol) == (n,) else None
    if array is None or not np.all(array > 0) or not np.all(np.isfinite(array)):
        raise field_error(StateError, "atol", atol,
                          f"must be a positive number or an array of shape ({n},) (the state "
                          f"vector: theta, base_twist, q, dq, then any controller states)")
    return array


def _settings(model, system, duration, method, rtol, atol, dt, adaptive, max_step, min_step,
              max_energy, max_strain):
    if method not in METHODS:
        raise field_error(StateError, "method", method, f"must be one of {list(METHODS)}")
    code = METHODS[method]
    rtol = _positive(rtol, "rtol")
    if not 1e-13 <= rtol < 1.0:
        raise field_error(StateError, "rtol", rtol, "must be in [1e-13 (round-off), 1)")
    fixed = method in FIXED_STEP or not as_flag(adaptive, "adaptive")
    if fixed and dt is None:
        raise field_error(StateError, "dt", dt, f"a step is needed: method {method!r} "
                          f"with adaptive={adaptive}")
    dt = 0.0 if dt is None else _positive(dt, "dt")
    strain_length = np.array([float(np.any(model.joint_stiffness[k] != 0.0))
                              for k in range(model.nv)])
    for layout in model.beams.values():
        for joint, length in zip(layout.joint_names, layout.joint_lengths, strict=True):
            strain_length[model.joint_slice(joint)] *= length
    return Settings(
        code, ORDERS[method] - 1, not fixed, dt, rtol, _atol(atol, state_size(system)),
        _positive(max_step, "max_step", allow_inf=True),
        0.0 if min_step is None else _positive(min_step, "min_step"), float(duration),
        math.nan if max_energy is None else _positive(max_energy, "max_energy", allow_inf=True),
        _positive(max_strain, "max_strain", allow_inf=True), strain_length)


def _component_name(model, controller_names, index):
    """Name of state component ``index``: theta[k], base_twist[k], q[coord], dq[coord] or a
    controller state (``controller_names``, as :attr:`CompiledLaws.controller_names`)."""
    names = coordinate_names(model)
    if index < 6:
        return f"base pose chart theta[{index}]"
    if index < 12:
        return f"base_twist[{index - 6}]"
    k = index - Q_START
    if k >= model.nq + model.nv:
        return f"controller state {controller_names[k - model.nq - model.nv]}"
    return f"q[{names[k]}]" if k < model.nq else f"dq[{names[k - model.nq]}]"


def _divergence_reason(run, status, detail, value):
    model, settings = run.model, run.settings
    if status == STATUS_NONFINITE:
        where = (_component_name(model, run.controller_names, detail) if detail >= 0
                 else "the state")
        return "non-finite state", f"{where} became non-finite (NaN or inf)"
    if status == STATUS_STEP_SIZE:
        return "step size", (f"the step size fell to {value:.3g} s (min_step "
                             f"{settings.min_step:g} s or round-off): stiff, singular or "
                             f"unstable; try method='radau' or check the model")
    if status == STATUS_ENERGY:
        return "energy", (f"the energy (kinetic + gravity + elastic) {value:.6g} J exceeds "
                          f"max_energy = {settings.max_energy:.6g} J")
    if status == STATUS_STRAIN:
        k = detail - Q_START
        length = settings.strain_length[k]
        scaled = ("" if length == 1.0
                  else f" (times its node length {length:.4g} m: {abs(value) * length:.6g})")
        return "strain", (f"{_component_name(model, run.controller_names, detail)} = "
                          f"{value:.6g}{scaled} exceeds "
                          f"max_strain = {settings.max_strain:g}")
    return "Newton iteration", (f"the Newton iteration did not converge at the fixed step "
                                f"{value:.3g} s")


class _Interrupt:
    """Turns Ctrl-C into a flag checked between chunks (main thread only)."""

    def __init__(self):
        self.requested = False
        self._previous = None

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self._previous = signal.signal(signal.SIGINT, self._handle)
        return self

    def _handle(self, signum, frame):
        self.requested = True

    def __exit__(self, *exc):
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)


def _progress_bar(progress, duration):
    enabled = sys.stderr.isatty() if progress is None else bool(progress)
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=duration, unit="s", desc="softloco", delay=0.5,
                bar_format="{l_bar}{bar}| {n:.3g}/{total:.3g} s simulated [{elapsed}<{remaining}]")


def _fingerprint(model, compiled, state, duration, sample_times, settings, fixed_base, loads):
    """sha256 of everything that determines a run (to check that a resume continues it)."""
    digest = hashlib.sha256()
    for array in _flat_arrays((tuple(model_arrays(model).values()), compiled.table, state.base_pose,
                               state.base_twist, state.q, state.dq, sample_times, settings.atol,
                               settings.strain_length)):
        digest.update(np.ascontiguousarray(array).tobytes())
    digest.update(json.dumps([compiled.description, float(duration), bool(fixed_base),
                              [type(load).__qualname__ for load in loads],
                              [settings.method, settings.adaptive, settings.dt, settings.rtol,
                               settings.max_step, settings.min_step, settings.max_energy,
                               settings.max_strain]], default=str).encode())
    return digest.hexdigest()


def _flat_arrays(items):
    """The arrays in a nest of tuples (None and scalars become 0-d arrays)."""
    for item in items:
        if isinstance(item, tuple):
            yield from _flat_arrays(item)
        else:
            yield np.asarray(item if item is not None else np.nan)


def model_description(model):
    """JSON-serialisable description of ``model`` (bodies, joints, inertias, gravity)."""
    bodies = []
    for j in range(model.nb):
        bodies.append({
            "name": model.body_names[j],
            "parent": model.body_names[model.parent[j]] if j > 0 else None,
            "joint": model.joint_name_of_body(j) if j > 0 else None,
            "joint_kind": int(model.joint_kind[j]),
            "joint_dof": int(model.joint_dof[j]),
            "placement": model.joint_placement[j].tolist(),
            "joint_basis": model.joint_basis[j, :, :model.joint_dof[j]].tolist(),
            "joint_offset": model.joint_offset[j].tolist(),
            "mass": float(model.body_mass[j]),
            "com": model.body_com[j].tolist(),
            "rotational_inertia": model.body_rotational_inertia[j].tolist(),
        })
    return {"bodies": bodies, "gravity": model.gravity.tolist(),
            "joint_stiffness": model.joint_stiffness.tolist(),
            "joint_damping": model.joint_damping.tolist(), "nq": model.nq, "nv": model.nv}


class _Run:
    """The state of one call of :func:`simulate` (Python side)."""

    def __init__(self, model, system, python, loads, point_rows, settings, sample_times,
                 metadata, fingerprint, controller_names):
        self.model, self.system, self.python, self.settings = model, system, python, settings
        #: the controller states: their names and the offset of their block in the state vector
        self.controller_names = controller_names
        self.controller_start = Q_START + model.nq + model.nv
        self.reporting = [load for load in loads if hasattr(load, "report")]
        self.point_rows = point_rows         # the compiled loads' rows (to name flow errors)
        self.metadata, self.fingerprint = metadata, fingerprint
        n, ns, implicit = state_size(system), sample_times.size, settings.method == METHOD_RADAU
        self.tab = tableau(settings.method)
        self.carry = new_carry(n, implicit)
        self.work = new_workspace(n, system.nq, implicit)
        self.samples = Samples(sample_times, np.zeros((ns, 4, 4)), np.zeros((ns, n)))
        self.records = new_records(ns, model.nb, model.nq, model.nv)
        self.reports = {}
        self.reported = 0
        self.wall_time = 0.0

    def advance(self, max_steps):
        """Let the compiled driver take up to ``max_steps`` steps, then add load reports."""
        advance(self.system, self.settings, self.tab, self.carry, self.work,
                self.samples, self.records, max_steps)
        self.report_new_samples(int(self.carry.counters[C_SAMPLE]))

    def report_new_samples(self, stop):
        """Call the loads' ``report`` at the samples ``reported`` to ``stop`` - 1; ``reported``
        counts the samples whose reports are all in, so it stays exact if a report raises."""
        for i in range(self.reported, stop):
            if self.reporting:
                self._report(i, self.reporting)
            self.reported = i + 1

    def _report(self, i, reporting):
        r = self.records                 # a sample of the run: a valid state, not checked again
        poses, twists, _ = body_motion(self.model.data, self.system.workspace,
                                       self.samples.pose[i], self.samples.y[i, 6:12], r.q[i],
                                       r.dq[i])
        for load in reporting:
            values = load.report(self.samples.times[i], self.model, poses, twists, r.q[i],
                                 r.dq[i])
            for name, value in values.items():
                self.reports.setdefault(name, []).append(np.asarray(value, dtype=float))

    def state(self, i):
        """The :class:`State` of sample i (imposed coordinates from their laws)."""
        r = self.records
        return State(self.samples.pose[i], self.samples.y[i, 6:12], r.q[i], r.dq[i])

    def trajectory(self, status, message=""):
        """The :class:`Trajectory` of the samples recorded so far."""
        k, r, c = self.reported, self.records, self.carry.counters
        statistics = Statistics(int(c[C_STEPS]), int(c[C_REJECTED]), int(c[C_NFEV]),
                                int(c[C_NJEV]), int(c[C_NLU]), self.wall_time)
        reports = {name: np.stack(values[:k]) for name, values in self.reports.items()}
        series = {name: getattr(r, name)[:k].copy() for name in Records._fields}
        return Trajectory(
            time=self.samples.times[:k].copy(), base_pose=self.samples.pose[:k].copy(),
            base_twist=self.samples.y[:k, 6:12].copy(), **series,
            controller_state=self.samples.y[:k, self.controller_start:].copy(),
            load_reports=reports, statistics=statistics, status=status, message=message,
            metadata=self.metadata, body_names=self.model.body_names,
            coordinate_names=coordinate_names(self.model),
            controller_names=self.controller_names, model=self.model)


def run_system(model, compiled, point_loads, python_loads, fixed_base, python_key=0):
    """The :class:`~softloco.integrate.system.RunSystem` (what the compiled right-hand side
    reads) of a run of ``model`` with the compiled laws ``compiled``
    (:func:`~softloco.integrate.laws.compile_laws`), the point loads ``point_loads``
    (:func:`~softloco.loads.points.compile_point_loads`), ``python_loads`` True if Python loads
    are called too, the base clamped or not (``fixed_base``) and the key of the run's
    :class:`~softloco.integrate.system.PythonInputs` (0: nothing in Python); its work arrays
    are new."""
    points = model.point_table
    return RunSystem(model.data, Workspace(model).data, points, model.modal_index,
                     np.asarray(model.gravity, dtype=float), point_loads,
                     new_point_motion(points), new_point_scratch(points.body.shape[0]),
                     compiled.table, compiled.imposed, bool(fixed_base), int(python_key),
                     len(compiled.python_laws), bool(python_loads or compiled.python_torques),
                     bool(python_loads or np.any(point_loads.added != 0.0)),
                     model.nq, model.nv, compiled.controller_states)


def simulate(model, initial_state, duration, *, method="dop853", rtol=1e-6, atol=1e-9,
             dt=None, adaptive=True, max_step=math.inf, min_step=None, samples=201,
             sample_times=None, motions=None, torques=None, loads=(), fixed_base=False,
             max_energy=None, max_strain=2.0 * math.pi, progress=None, output=None,
             checkpoint_every=None, resume=False, overwrite=False):
    """Integrate ``model`` from ``initial_state`` over ``duration`` seconds.

    Parameters
    ----------
    model : Model
    initial_state : State
        At t = 0. Coordinates of imposed joints are replaced by their laws' values.
    duration : float
        Simulated time, s.
    method : {"dop853", "dopri5", "radau", "rk4", "verlet"}
        Adaptive explicit pairs of order 8 and 5 (DOPRI5 is ode45's method), Radau IIA of order
        5 for stiff systems (fine beam meshes), classical RK4 with the fixed step ``dt``, or
        position Verlet with the fixed step ``dt`` (PyElastica's scheme, one evaluation per
        step, for undamped oscillatory systems: :mod:`softloco.integrate.verlet`).
        All integrate the base pose on SE(3) (Munthe-Kaas): see docs/integration.md.
    rtol, atol : float, and float or (n,) array
        Tolerances of the adaptive methods on the state vector ``[theta, base_twist, q, dq]``
        (units of each component: m, rad, m/s, rad/s).
    dt : float, optional
        Step of RK4, of position Verlet and of any method with ``adaptive=False`` (s); first
        step otherwise.
    max_step, min_step : float
        Bounds on the step (s). A step that must fall below ``min_step`` (default: round-off)
        stops the run as diverged.
    samples, sample_times :
        Output times: ``samples`` evenly spaced on [0, duration] (default 201), or the sorted
        array ``sample_times`` (s). Values there come from each method's dense output.
    motions, torques : dict
        Joint laws keyed by joint name (a beam's strain joints too: ``"eel.strain[3]"``) or
        ``"joint[k]"``; whole-beam laws (:mod:`softloco.integrate.beam_laws`) in ``motions``
        keyed by a beam's name; :class:`~softloco.integrate.laws.BasePD` in ``torques`` keyed by
        the reference body's name. See :mod:`softloco.integrate.laws` and docs/integration.md.
    loads : sequence
        Load objects (``wrenches`` and optionally ``report``, docs/integration.md); their
        wrenches add up. Gravity comes from the model.
    fixed_base : bool
        Hold the base acceleration at zero (a clamp when the initial twist is zero).
    max_energy : float, optional
        Divergence limit on |kinetic + gravity + elastic energy| (J); default
        ``1e6 (|E(0)| + 1 J)``; ``inf`` disables the check.
    max_strain : float
        Divergence limit on the deformation of the joints with a passive stiffness: for a beam
        strain joint, its strain |q| (1/m) times the length L_k of its node, i.e. the rotation
        (rad) or the stretch or shear (m) over the node; |q| for other sprung joints. Default
        2 pi (a full turn over one node); ``inf`` disables it.
    progress : bool, optional
        Show a progress bar (tqdm) on stderr; default: only when stderr is a terminal.
    output : str or Path, optional
        HDF5 result file written at the end of the run, whatever its status
        (docs/result-files.md); it includes a checkpoint of the integrator. Checked before the
        run: its folder must exist and be writable, and an existing file there must be a
        softloco result (anything else, or a link, FIFO or device, is refused).
    checkpoint_every : float, optional
        Also write ``output`` every ``checkpoint_every`` seconds of wall time.
    resume : bool
        Continue the run saved in ``output`` (a checkpoint of this very run: same model, laws,
        initial state and settings, which is checked) instead of starting afresh; the result is
        the one an uninterrupted run gives.
    overwrite : bool
        Replace whatever ``output`` names (a file other than a result, a link, a FIFO).

    Returns
    -------
    Trajectory
        With status "completed", or "interrupted" after Ctrl-C (what was computed is returned
        and, with ``output``, saved and resumable).

    Raises
    ------
    DivergenceError
        The run diverged; the message names the time and the quantity, and the error carries
        the trajectory up to that time.
    OutputError
        ``output`` is unfit (before the run), or could not be written (after it: the error
        carries the trajectory). Any other exception raised inside the run (by a load, a law,
        Ctrl-C outside the main thread) carries the samples computed before it as
        ``error.trajectory``, also written to ``output`` with a checkpoint to resume from.
    """
    if not isinstance(model, Model):
        raise field_error(StateError, "model", model, "must be a softloco Model")
    check_state_for(model, initial_state)
    duration = _positive(duration, "duration")
    fixed_base = as_flag(fixed_base, "fixed_base")
    times = _sample_times(duration, samples, sample_times, _bytes_per_sample(model))
    compiled = compile_laws(model, motions, torques)
    loads = tuple(loads)
    for load in loads:
        if not callable(getattr(load, "wrenches", None)):
            raise field_error(StateError, "loads", load, "each load needs a wrenches() method")
    point_loads, python_loads, point_rows = compile_point_loads(model, loads)
    python = PythonInputs(model, compiled.python_laws, compiled.python_torques, python_loads)
    system = run_system(model, compiled, point_loads, bool(python_loads), fixed_base, python.key)
    settings = _settings(model, system, duration, method, rtol, atol, dt, adaptive, max_step,
                         min_step, max_energy, max_strain)
    if checkpoint_every is not None and output is None:
        raise field_error(StateError, "checkpoint_every", checkpoint_every,
                          "needs an output file to write to")
    resume = as_flag(resume, "resume")
    if resume and output is None:
        raise field_error(StateError, "resume", True, "needs the output file to resume from")
    if output is not None:
        output = check_output(output, overwrite, resume)
    fingerprint = _fingerprint(model, compiled, initial_state, duration, times, settings,
                               fixed_base, loads)
    metadata = _metadata(model, compiled, initial_state, duration, times, settings, method,
                         fixed_base, loads, fingerprint)
    run = _Run(model, system, python, loads, point_rows, settings, times, metadata, fingerprint,
               compiled.controller_names)
    if resume:
        _restore(run, output)
    else:
        _load_initial_state(run, initial_state)
    return _integrate(run, progress, output, checkpoint_every)


def _load_initial_state(run, state):
    carry, nq = run.carry, run.model.nq
    carry.anchor[:] = state.base_pose
    carry.y[6:12] = state.base_twist
    carry.y[Q_START:Q_START + nq] = state.q
    carry.y[Q_START + nq:Q_START + nq + run.model.nv] = state.dq


def _restore(run, output):
    from softloco.io.results import read_checkpoint

    read_checkpoint(output, run)


def _metadata(model, compiled, state, duration, times, settings, method, fixed_base, loads,
              fingerprint):
    from softloco import __version__

    return {
        "softloco_version": __version__,
        "model": model_description(model),
        "parameters": {
            "duration": duration, "sample_times": times.tolist(), "fixed_base": fixed_base,
            "initial_state": {"base_pose": state.base_pose.tolist(),
                              "base_twist": state.base_twist.tolist(),
                              "q": state.q.tolist(), "dq": state.dq.tolist()},
            "laws": compiled.description,
            "loads": [load.describe() if hasattr(load, "describe") else type(load).__qualname__
                      for load in loads],
        },
        "integrator": {
            "method": method, "adaptive": settings.adaptive, "dt": settings.dt,
            "rtol": settings.rtol, "atol": settings.atol.tolist(),
            "max_step": settings.max_step, "min_step": settings.min_step,
            "max_energy": settings.max_energy, "max_strain": settings.max_strain,
        },
        "fingerprint": fingerprint,
    }


def _integrate(run, progress, output, checkpoint_every):
    """Advance in chunks until the end, a divergence or Ctrl-C; build the Trajectory."""
    carry, settings = run.carry, run.settings
    bar = _progress_bar(progress, settings.t_end - carry.scalars[S_TIME])
    steps_per_chunk, last_checkpoint, shown = 16, time.perf_counter(), 0.0
    with _Interrupt() as interrupt:
        consistent = _copied(carry)
        try:
            while carry.counters[C_STATUS] == STATUS_RUNNING and not interrupt.requested:
                start = time.perf_counter()
                run.advance(steps_per_chunk)
                elapsed = time.perf_counter() - start
                run.wall_time += elapsed
                steps_per_chunk = int(min(max(steps_per_chunk * CHUNK_SECONDS
                                              / max(elapsed, 1e-4), 4), 1_000_000))
                if bar is not None:
                    bar.update(carry.scalars[S_TIME] - shown)
                    shown = carry.scalars[S_TIME]
                if checkpoint_every is not None and \
                        time.perf_counter() - last_checkpoint > checkpoint_every:
                    _save(run, output, run.trajectory("running"))
                    last_checkpoint = time.perf_counter()
                consistent = _copied(carry)
        except (SingularInertiaError, FlowDomainError) as error:   # name it, keep the samples
            named = (error.for_model(run.model) if isinstance(error, SingularInertiaError)
                     else flow_domain_error(error, run.point_rows))
            _keep_partial(run, consistent, output, named)
            raise named from None
        except BaseException as error:
            _keep_partial(run, consistent, output, error)
            raise
        finally:
            if bar is not None:
                bar.close()
    return _finish(run, output, interrupt.requested)


def _copied(carry):
    """A copy of the arrays of ``carry`` (a few KB; the Jacobian, (n, n), for Radau)."""
    return tuple(array.copy() for array in carry)


def _keep_partial(run, consistent, output, error):
    """After ``error`` escaped a chunk: keep every sample written, put back the carry copied
    before the chunk (``consistent``: a chunk that raised leaves it half-updated), attach the
    trajectory to the error and write it with that checkpoint.

    Resuming from it retakes the chunk's steps (the samples written again are the same), so it
    gives the uninterrupted run.
    """
    written = int(run.carry.counters[C_SAMPLE])
    for array, saved in zip(run.carry, consistent, strict=True):
        array[...] = saved
    try:
        run.report_new_samples(written)
    except BaseException as report_error:   # the samples reported before it are kept
        error.add_note(f"softloco: a load's report() also failed: {report_error!r}")
    last = run.samples.times[run.reported - 1] if run.reported else math.nan
    trajectory = run.trajectory("diverged", f"stopped by {type(error).__name__} after "
                                            f"t = {last:.9g} s: {error}")
    error.trajectory = trajectory
    _save_noting_failure(run, output, trajectory, error)


def _save(run, output, trajectory):
    """Write ``trajectory`` and the checkpoint of ``run`` to ``output`` (if any); an
    :class:`OutputError` then carries the trajectory, so the result is never lost."""
    if output is None:
        return
    try:
        write_checkpoint(output, trajectory, run)
    except OutputError as error:
        error.trajectory = trajectory
        raise


def _save_noting_failure(run, output, trajectory, error):
    """:func:`_save`, a failure to write becoming a note of ``error`` (raised next)."""
    try:
        _save(run, output, trajectory)
    except OutputError as write_error:
        error.add_note(f"softloco: {write_error}")


def _finish(run, output, interrupted):
    carry = run.carry
    status = int(carry.counters[C_STATUS])
    t = float(carry.scalars[S_TIME])
    if status == STATUS_FINISHED:
        trajectory = run.trajectory("completed")
    elif status == STATUS_RUNNING and interrupted:
        trajectory = run.trajectory("interrupted", f"interrupted (Ctrl-C) at t = {t:.9g} s")
    else:
        quantity, reason = _divergence_reason(run, status, int(carry.counters[C_DETAIL]),
                                              float(carry.scalars[S_VALUE]))
        kept = run.reported
        last = run.samples.times[kept - 1] if kept else math.nan
        message = (f"simulation diverged at t = {t:.9g} s: {reason}; the {kept} samples up to "
                   f"t = {last:.9g} s are kept (DivergenceError.trajectory)")
        trajectory = run.trajectory("diverged", message)
        error = DivergenceError(message, t, quantity, trajectory)
        _save_noting_failure(run, output, trajectory, error)
        raise error
    _save(run, output, trajectory)
    return trajectory

