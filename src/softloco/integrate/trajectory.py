"""The result of a run: time series at the sample times, statistics and metadata."""

import csv
from dataclasses import dataclass, field

import numpy as np

from softloco.state import State


@dataclass(frozen=True)
class Statistics:
    """Cost of a run.

    steps : accepted steps; rejected : rejected step attempts; rhs_evaluations : evaluations of
    the right-hand side (Jacobian columns and dense-output stages included); jacobians : Jacobian
    evaluations; lu_decompositions : factorisations of the Newton matrices (Radau); wall_time :
    seconds spent integrating and recording (compilation excluded when cached).
    """

    steps: int = 0
    rejected: int = 0
    rhs_evaluations: int = 0
    jacobians: int = 0
    lu_decompositions: int = 0
    wall_time: float = 0.0


#: the time series of a Trajectory: name -> (unit, what the array holds)
SERIES = {
    "time": ("s", "(ns,) sample times"),
    "base_pose": ("m", "(ns, 4, 4) reference body pose g_0, body to world"),
    "base_twist": ("m/s, rad/s", "(ns, 6) eta_0 = [v; w], body frame"),
    "base_acceleration": ("m/s^2, rad/s^2", "(ns, 6) d eta_0/dt, body frame"),
    "q": ("rad or m", "(ns, nq) joint coordinates"),
    "dq": ("rad/s or m/s", "(ns, nv) joint velocities"),
    "ddq": ("rad/s^2 or m/s^2", "(ns, nv) joint accelerations"),
    "joint_torque": ("N m or N", "(ns, nv) actuation torques (passive spring-dampers excluded)"),
    "body_wrench": ("N, N m", "(ns, nb, 6) wrench of the parent on each body through its "
                              "joint, body frame, about the body origin"),
    "spatial_momentum": ("kg m/s, kg m^2/s", "(ns, 6) total momentum, world frame, about the "
                                             "world origin"),
    "kinetic_energy": ("J", "(ns,)"),
    "potential_energy": ("J", "(ns,) gravity, relative to the world origin"),
    "elastic_energy": ("J", "(ns,) joints' passive springs 1/2 q^T K q and modes 1/2 r^T K r"),
    "controller_state": ("per state", "(ns, nc) controller states, named by controller_names: "
                                      "'<coordinate>.integral' (integral of the error, rad s "
                                      "or m s), '<coordinate>.actuator' (the lagged torque, N m "
                                      "or N), '<base>.integral[k]', '<base>.actuator[k]' (a "
                                      "BasePD), '<base>.servo[2i]' and '[2i+1]' (a "
                                      "WingbeatControl's modulation m_i, rad, and its rate)"),
}


@dataclass(frozen=True)
class Trajectory:
    """Time series of a run at its sample times (the arrays of :data:`SERIES`), plus
    ``load_reports`` ({name: (ns, ...) array} from the loads' ``report``), ``statistics``
    (:class:`Statistics`), ``status`` ("completed", "interrupted" or "diverged"), ``message``,
    ``metadata`` (a JSON-serialisable dict: model, parameters, integrator, softloco version),
    ``body_names``, ``coordinate_names`` (one per joint coordinate, ``"joint"`` or
    ``"joint[k]"``), ``controller_names`` (one per controller state), and ``model``, the
    :class:`~softloco.Model` of the run (rebuilt by ``load_result`` from the description the
    result file stores; None when it has none), for the readouts
    (``beam_shape_series(trajectory.model, trajectory, "tail")``).

    A run that stopped early holds the samples computed up to the stop. ``print(trajectory)``
    shows a short summary, not the arrays.
    """

    time: np.ndarray
    base_pose: np.ndarray
    base_twist: np.ndarray
    base_acceleration: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    joint_torque: np.ndarray
    body_wrench: np.ndarray
    spatial_momentum: np.ndarray
    kinetic_energy: np.ndarray
    potential_energy: np.ndarray
    elastic_energy: np.ndarray
    controller_state: np.ndarray
    load_reports: dict = field(default_factory=dict)
    statistics: Statistics = field(default_factory=Statistics)
    status: str = "completed"
    message: str = ""
    metadata: dict = field(default_factory=dict)
    body_names: tuple = ()
    coordinate_names: tuple = ()
    controller_names: tuple = ()
    model: object = None

    def __len__(self):
        return self.time.shape[0]

    def __repr__(self):
        """One line: status, samples and time span, bodies, coordinates, steps, reports."""
        span = f"t = {self.time[0]:.6g} .. {self.time[-1]:.6g} s" if len(self) else "no samples"
        names = list(self.load_reports)
        reports = ", ".join(names[:4]) + (f", ... ({len(names)} in all)" if len(names) > 4
                                          else "") if names else "none"
        return (f"Trajectory({self.status}, {len(self)} samples, {span}, "
                f"{len(self.body_names)} bodies, {len(self.coordinate_names)} coordinates, "
                f"{self.statistics.steps} steps in {self.statistics.wall_time:.3g} s, "
                f"load reports: {reports})")

    def state(self, index):
        """The :class:`~softloco.State` at sample ``index``."""
        return State(self.base_pose[index], self.base_twist[index], self.q[index],
                     self.dq[index])

    def save(self, path, overwrite=False):
        """Write the trajectory to an HDF5 file (layout: docs/result-files.md); an existing file
        that is not a softloco result is replaced only if ``overwrite``."""
        from softloco.io.results import save_result

        return save_result(self, path, overwrite)

    def to_csv(self, path):
        """Write every time series (and load report) as CSV columns, one row per sample.

        Columns are named ``series[component]``, e.g. ``q[hinge]``, ``base_twist[wz]``,
        ``body_wrench[arm.fx]``; the base pose is written as its position ``base_position[x]``
        (``y``, ``z``) and its rotation matrix entries ``base_rotation[R00]`` ... ``[R22]``
        (row i, column j).
        """
        names, columns = ["time"], [self.time[:, None]]
        for name, array in self._csv_series():
            labels = _component_labels(name, array.shape[1:], self)
            names.extend(f"{name}[{label}]" for label in labels) if labels else names.append(name)
            columns.append(array.reshape(len(self), -1))
        table = np.hstack(columns) if len(self) else np.zeros((0, len(names)))
        with open(path, "w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(names)
            writer.writerows(table.tolist())
        return path

    def _csv_series(self):
        pose = self.base_pose
        yield "base_position", pose[:, :3, 3]
        yield "base_rotation", pose[:, :3, :3]
        for name in SERIES:
            if name not in ("time", "base_pose"):
                yield name, getattr(self, name)
        for name, array in self.load_reports.items():
            yield name, np.asarray(array).reshape(len(self), -1)


_TWIST = ("vx", "vy", "vz", "wx", "wy", "wz")
_WRENCH = ("fx", "fy", "fz", "mx", "my", "mz")


def _component_labels(name, shape, trajectory):
    """Column labels of one series whose per-sample shape is ``shape``."""
    if name in ("q", "dq", "ddq", "joint_torque"):
        return list(trajectory.coordinate_names)
    if name == "controller_state":
        return list(trajectory.controller_names)
    if name == "body_wrench":
        return [f"{body}.{c}" for body in trajectory.body_names for c in _WRENCH]
    if name == "base_rotation":
        return [f"R{i}{j}" for i in range(3) for j in range(3)]
    if name == "base_position":
        return ["x", "y", "z"]
    if name in ("base_twist", "base_acceleration"):
        return list(_TWIST)
    if name == "spatial_momentum":
        return ["px", "py", "pz", "Lx", "Ly", "Lz"]
    if not shape:
        return []
    return [str(k) for k in range(int(np.prod(shape)))]
