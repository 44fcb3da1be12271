"""The continuum snake of PyElastica's example on an anisotropic frictional plane
(``continuum-snake.toml``, next to this module; docs/contact.md).

A 1 m rod (radius 0.025 m, density 1000 kg/m^3, E = 1e7 Pa) on the ground under gravity,
driven by a travelling wave of muscle torque (a beta spline along the body, period 2 s), with
kinetic friction coefficients (forward, backward, lateral) = (1, 1.5, 2) mu,
``mu = L / (T^2 g Fr)``, Froude number 0.1. World axes as PyElastica's: gravity along -y, the
rod along +z at rest, lateral x. The metrics are those of PyElastica's post-processing
(:func:`projected_velocity`).
"""

import re
from dataclasses import dataclass

import numpy as np

from softloco.dynamics.kinematics import center_of_mass
from softloco.errors import ModelError, field_error
from softloco.io.modelfile import loads_model_file
from softloco.scenarios.files import scenario_file

PERIOD = 2.0
BEAM = "snake"
#: output samples per second (PyElastica's example records at 60 frames per second)
SAMPLE_RATE = 60.0


def projected_velocity(time, com_position, com_velocity, period):
    """PyElastica's ``compute_projected_velocity``, step for step: the direction of travel is
    the mean, over the periods but the first and last, of the per-period mean displacement of
    the centre of mass; the velocity of the centre of mass (ns, 3) is projected on it.
    Returns ``(forward (ns, 3), lateral (ns, 3), mean forward, mean lateral)``: the means are the
    z and x components of the projected (forward) velocity averaged from sample
    ``2 period_step``, ``period_step = int(period / dt_per_period) + 1`` (PyElastica's formula,
    with ``dt_per_period`` the sampling step over the period)."""
    time_per_period = np.asarray(time) / period
    com_position, com_velocity = np.asarray(com_position), np.asarray(com_velocity)
    period_step, periods = _periods(time, period)
    if periods < 3:
        raise field_error(ModelError, "samples", len(time_per_period),
                          f"must cover 3 blocks of {period_step} samples (PyElastica's "
                          f"post-processing leaves the first and last out)")
    means = np.array([np.mean(com_position[(i + 1) * period_step:(i + 2) * period_step]
                              - com_position[i * period_step:(i + 1) * period_step], axis=0)
                      for i in range(1, periods - 1)])
    direction = np.mean(means, axis=0)
    direction /= np.linalg.norm(direction)
    forward = np.outer(com_velocity @ direction, direction)
    lateral = com_velocity - forward
    average = np.mean(forward[period_step * 2:], axis=0)
    return forward, lateral, float(average[2]), float(average[0])


def _periods(time, period):
    """PyElastica's ``period_step`` (samples) and the number of whole blocks of it in ``time``."""
    step = int(period / ((time[-1] - time[-2]) / period)) + 1
    return step, int(len(time) / step)


def com_series(model, trajectory):
    """Centre-of-mass positions and velocities (ns, 3) of ``trajectory``, world (m, m/s)."""
    position = np.array([center_of_mass(model, trajectory.state(i))
                         for i in range(len(trajectory))])
    return position, trajectory.spatial_momentum[:, :3] / model.total_mass


@dataclass
class SnakeRun:
    """A run: its model file ``spec``, ``trajectory``, centre-of-mass series and ``metrics``."""

    spec: object
    trajectory: object
    com_position: np.ndarray
    com_velocity: np.ndarray
    metrics: dict


def snake_metrics(model, trajectory, period=PERIOD):
    """``(com position, com velocity, metrics)`` of a snake run: PyElastica's mean forward and
    lateral velocities (m/s; None for a run shorter than its post-processing needs), the centre
    of mass's travel (m), the integrator's statistics."""
    position, velocity = com_series(model, trajectory)
    forward = lateral = None                    # a run too short for the post-processing
    if _periods(trajectory.time, period)[1] >= 3:
        _, _, forward, lateral = projected_velocity(trajectory.time, position, velocity, period)
    metrics = {
        "mean_forward_velocity_m_s": forward,
        "mean_lateral_velocity_m_s": lateral,
        "com_travel_m": (position[-1] - position[0]).tolist(),
        "duration_s": float(trajectory.time[-1]),
        "status": trajectory.status,
        "steps": int(trajectory.statistics.steps),
        "wall_time_s": float(trajectory.statistics.wall_time),
    }
    return position, velocity, metrics


def snake_file(segments=50, gauss_points=1):
    """The :class:`~softloco.io.modelfile.ModelFile` of the shipped ``continuum-snake.toml``
    with ``segments`` segments and ``gauss_points`` contact points per segment."""
    path = scenario_file("continuum-snake")
    text = re.sub(r"segments = \d+, gauss_points = \d+",
                  f"segments = {int(segments)}, gauss_points = {int(gauss_points)}",
                  path.read_text(encoding="utf-8"))
    return loads_model_file(text, str(path), path.parent)


def run(duration=None, output=None, overwrite=False, segments=50, gauss_points=1, **settings):
    """Run the shipped ``continuum-snake.toml`` (``duration`` s, default its 11.01 periods,
    sampled at :data:`SAMPLE_RATE`; ``segments`` and ``gauss_points`` of its beam; ``settings``
    override its [simulation] keys: ``method``, ``rtol``, ``atol``, ``samples``...)."""
    spec = snake_file(segments, gauss_points)
    changes = dict(settings)
    if duration is not None:
        changes["duration"] = duration
        changes.setdefault("samples", int(round(duration * SAMPLE_RATE)) + 1)
    trajectory = spec.simulate(output=output, overwrite=overwrite, **changes)
    position, velocity, metrics = snake_metrics(spec.model, trajectory)
    return SnakeRun(spec, trajectory, position, velocity, metrics)
