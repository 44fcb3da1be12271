"""Figures and animation of the hovering MAV (the paper's Figs 4-6)."""

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from softloco.viz.animation import frame_samples, save_animation, save_figure  # noqa: E402


def _time_plot(run, series, ylabel, title, path, weight=False):
    """One figure of the time series ``{label: (ns,) array}`` of ``run`` against time."""
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    for label, values in series.items():
        ax.plot(run.trajectory.time, values, label=label)
    if weight:
        ax.axhline(run.metrics["weight_N"], color="k", lw=0.8, ls="--", label="weight")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(f"MAV ({run.parameters.name} parameters): {title}")
    ax.legend()
    ax.grid(alpha=0.3)
    return save_figure(fig, path)


def plot_angles(run, path):
    """Fig. 5a: stroke angle and tip twist of the right wing (deg) against time."""
    return _time_plot(run, {"flapping angle (stroke)": np.degrees(run.stroke[:, 0]),
                            "passive torsion angle at the tip": np.degrees(run.twist[:, 0])},
                      "angle [deg]", "stroke and tip twist, right wing", path)


def plot_position(run, path):
    """Fig. 5b: position of the body's centre (m) against time."""
    p = run.trajectory.base_pose[:, :3, 3]
    return _time_plot(run, {name: p[:, k] for k, name in enumerate(("X0", "Y0", "Z0"))},
                      "position [m]", "position of the body", path)


def plot_forces(run, path):
    """Fig. 6a: aerodynamic lift and drag of both wings (N) against time."""
    from softloco.scenarios.mav_hovering import WINGS

    reports = run.trajectory.load_reports
    return _time_plot(run, {"lift": sum(reports[f"{w}.lift"] for w in WINGS),
                            "drag": sum(reports[f"{w}.drag"] for w in WINGS)},
                      "aerodynamic force [N]", "lift and drag, both wings", path, weight=True)


def plot_root_torques(run, path):
    """Fig. 6b: torques (N m) between the right wing and the thorax, in the hinge frame
    (z: the stroke actuation)."""
    from softloco.scenarios.mav_hovering import HUBS

    torque = run.trajectory.body_wrench[:, run.model.body_index(HUBS[0]), 3:]
    return _time_plot(run, {name: torque[:, k] for k, name in enumerate(("tau_x", "tau_y", "tau_z"))},
                      "internal torque [N m]", "reaction torques at the right wing root", path)


def _cycle_means(time, value, period):
    """Mid-cycle times and means of ``value`` over each whole stroke cycle."""
    count = int(math.floor(time[-1] / period + 1e-9))
    masks = [(time >= k * period - 1e-12) & (time <= (k + 1) * period + 1e-12)
             for k in range(count)]
    return np.array([(k + 0.5) * period for k in range(count)]), \
        np.array([value[m].mean() for m in masks])


def plot_hover(run, path):
    """The controlled flight: pitch (deg, about s0) within each cycle and averaged over each
    cycle against its set point; altitude (m) and its cycle means against the commanded
    altitude; the stroke amplitude and offset the controller commands (right wing, deg)."""
    from softloco.spatial.lie import log_so3

    time, pose, period = run.trajectory.time, run.trajectory.base_pose, run.parameters.period
    control, m = run.control, run.metrics
    pitch = np.degrees([log_so3(g[:3, :3])[0] for g in pose])
    altitude = pose[:, 2, 3]
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True, constrained_layout=True)
    axes[0].plot(time, pitch, lw=0.8, label="pitch (within the cycle)")
    axes[0].plot(*_cycle_means(time, pitch, period), "o-", label="cycle mean")
    axes[0].axhline(m["pitch_set_point_deg"], color="k", ls="--", lw=0.8, label="set point")
    axes[0].set_ylabel("pitch [deg]")
    axes[1].plot(time, altitude, lw=0.8, label="altitude")
    axes[1].plot(*_cycle_means(time, altitude, period), "o-", label="cycle mean")
    axes[1].plot(time, control.target_altitude(time, altitude[0]), "k--", lw=0.8,
                 label="commanded")
    axes[1].set_ylabel("Z0 [m]")
    stroke = np.degrees(run.stroke[:, 0])
    centres, offset = _cycle_means(time, stroke, period)
    amplitude = [0.5 * np.ptp(stroke[(time >= c - period / 2) & (time <= c + period / 2)])
                 for c in centres]
    axes[2].plot(time, stroke, lw=0.6, label="stroke (right wing)")
    axes[2].plot(centres, amplitude, "o-", label="cycle amplitude")
    axes[2].plot(centres, offset, "s-", label="cycle offset")
    axes[2].set_ylabel("stroke [deg]")
    axes[2].set_xlabel("time [s]")
    axes[0].axvspan(0.0, m["judged_from_s"], color="0.9", label="ramp and settling")
    for ax in axes:
        ax.legend(fontsize=7, loc="best")
        ax.grid(alpha=0.3)
    axes[0].set_title(f"MAV ({run.parameters.name} parameters) under the hover controller")
    return save_figure(fig, path)


def write_figures(run, folder):
    """All four figures into ``folder`` (and, under a hover controller, its figure); returns
    their paths."""
    paths = [plot_angles(run, folder / "mav_angles.png"),
             plot_position(run, folder / "mav_position.png"),
             plot_forces(run, folder / "mav_forces.png"),
             plot_root_torques(run, folder / "mav_root_torques.png")]
    if run.control is not None:
        paths.append(plot_hover(run, folder / "mav_hover_control.png"))
    return paths


def _ellipse_outline(pose, a, b, n=40):
    """Outline (n, 3) of the ellipsoid's section in its (s0, a0) plane, world frame."""
    u = np.linspace(0.0, 2 * math.pi, n)
    local = np.column_stack((a * np.cos(u), np.zeros(n), b * np.sin(u), np.ones(n)))
    return (pose @ local.T).T[:, :3]


def animate(run, path, frames=80, fps=20):
    """Fig. 4: the MAV in 3D (body outline, wing leading and trailing edges), ``frames``
    evenly spaced samples; returns the path written (.mp4 or .gif). The lines are drawn once
    and moved from frame to frame (clearing the 3-D axes at every frame cost most of the
    animation's time)."""
    from softloco.scenarios.mav_hovering import WINGS, wing_outline

    traj, p = run.trajectory, run.parameters
    picks = frame_samples(len(traj), frames)
    fig = plt.figure(figsize=(6, 6))
    ax = fig.add_subplot(projection="3d")
    centre = traj.base_pose[:, :3, 3]
    reach = p.span + p.half_length
    body, = ax.plot([], [], [], color="0.3")
    wings = [(ax.plot([], [], [], color="tab:blue")[0], ax.plot([], [], [], color="k", lw=2)[0])
             for _ in WINGS]
    path_line, = ax.plot([], [], [], color="tab:red", lw=0.8)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")

    def update(k):
        i = picks[k]
        state = traj.state(i)
        body.set_data_3d(*_ellipse_outline(traj.base_pose[i], p.half_width, p.half_length).T)
        for wing, (outline_line, leading_line) in zip(WINGS, wings, strict=True):
            leading, trailing = wing_outline(run.model, state, wing, p)
            outline_line.set_data_3d(*np.concatenate((leading, trailing[::-1], leading[:1])).T)
            leading_line.set_data_3d(*leading.T)
        path_line.set_data_3d(*centre[: i + 1].T)
        c = centre[i]
        ax.set_xlim(c[0] - reach, c[0] + reach)
        ax.set_ylim(c[1] - reach, c[1] + reach)
        ax.set_zlim(c[2] - reach, c[2] + reach)
        ax.set_title(f"t = {traj.time[i]:.3f} s")

    return save_animation(fig, update, len(picks), path, fps)
