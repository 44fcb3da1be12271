"""Figures and animation of the dead fish in the vortex street (the paper's Fig. 7)."""

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from softloco.viz.animation import frame_samples, save_animation, save_figure  # noqa: E402


def _vortices(ax, run, t, window, dx=0.0, dy=0.0):
    """Draw the street's vortices at time t inside the x-window (red: counter-clockwise)."""
    if not run.vortices:
        return
    positions, circulations = run.flow.vortices(t)
    inside = (positions[:, 0] > window[0]) & (positions[:, 0] < window[1])
    for (x, y), gamma in zip(positions[inside], circulations[inside], strict=True):
        ax.add_patch(plt.Circle((x + dx, y + dy), run.parameters.core_radius, fill=False,
                                color="tab:red" if gamma > 0 else "tab:blue", lw=1.2))


def plot_snapshots(run, path, count=6):
    """Fig. 7: the body over the last vortex period, one snapshot per row (offset downwards),
    with the vortices drawn at each instant."""
    traj, p = run.trajectory, run.parameters
    period = 2 * math.pi / p.passage_frequency
    start = max(traj.time[0], traj.time[-1] - period)
    picks = [int(np.argmin(np.abs(traj.time - t)))
             for t in np.linspace(start, traj.time[-1], count, endpoint=False)]
    step = 1.6 * p.gap
    fig, ax = plt.subplots(figsize=(6, 1.2 + 1.1 * count), constrained_layout=True)
    for row, i in enumerate(picks):
        line = run.centre_line[i]
        centre = line[:, 0].mean()
        window = (centre - 1.5 * p.length, centre + 1.5 * p.length)
        dy = -row * step
        # each row is centred on the body: the snapshots line up as in the paper's figure
        _vortices(ax, run, traj.time[i], window, dx=-centre, dy=dy)
        ax.plot(line[:, 0] - centre, line[:, 1] + dy, color="k", lw=2)
        ax.plot(line[0, 0] - centre, line[0, 1] + dy, "o", color="k", ms=3)
        ax.text(-1.5 * p.length, dy + 0.3 * step, f"+{traj.time[i] - traj.time[picks[0]]:.3f} s", fontsize=8)
    ax.set_aspect("equal")
    ax.set_xlim(-1.5 * p.length, 1.5 * p.length)
    ax.set_xlabel("x - x_body [m] (stream along +x)")
    ax.set_yticks([])
    ax.set_title("Dead fish over one vortex period" + ("" if run.vortices else " (no vortices)"))
    return save_figure(fig, path)


def plot_head_trajectory(run, path):
    """The nose's path in the plane and its streamwise position against time."""
    t, nose = run.trajectory.time, run.centre_line[:, 0]
    fig, (ax_xy, ax_x) = plt.subplots(2, 1, figsize=(7, 6), constrained_layout=True)
    ax_xy.plot(nose[:, 0], nose[:, 1])
    ax_xy.set_xlabel("x [m]")
    ax_xy.set_ylabel("y [m]")
    ax_xy.set_title("Path of the nose (stream along +x)")
    ax_xy.set_aspect("equal", adjustable="datalim")
    ax_x.plot(t, nose[:, 0], label="nose x")
    ax_x.set_xlabel("time [s]")
    ax_x.set_ylabel("x [m]")
    ax_x.grid(alpha=0.3)
    ax_x.legend()
    return save_figure(fig, path)


def plot_lateral_oscillation(run, path):
    """Lateral displacement of the nose and tail against time, with the lateral velocity of the
    street at the nose (the vortex passage) on a second axis."""
    t, line = run.trajectory.time, run.centre_line
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    ax.plot(t, line[:, 0, 1], label="nose y")
    ax.plot(t, line[:, -1, 1], label="tail y")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("lateral position [m]")
    ax.grid(alpha=0.3)
    flow_axis = ax.twinx()
    lateral = [run.flow.evaluate(line[i, :1], t[i]).velocity[0, 1] for i in range(len(t))]
    flow_axis.plot(t, lateral, color="0.6", lw=0.8, label="street v_y at the nose")
    flow_axis.set_ylabel("flow v_y [m/s]")
    lines = ax.get_lines() + flow_axis.get_lines()
    ax.legend(lines, [ln.get_label() for ln in lines], fontsize=8)
    omega_s = run.parameters.passage_frequency
    ax.set_title(f"Lateral oscillation; vortex passage omega_s = {omega_s:.2f} rad/s")
    return save_figure(fig, path)


def write_figures(run, folder):
    """All three figures into ``folder``; returns their paths."""
    return [plot_snapshots(run, folder / "fish_snapshots.png"),
            plot_head_trajectory(run, folder / "fish_head_trajectory.png"),
            plot_lateral_oscillation(run, folder / "fish_lateral_oscillation.png")]


def animate(run, path, frames=80, fps=20):
    """The fish and the vortices in the plane, following the body; returns the path written."""
    traj, p = run.trajectory, run.parameters
    picks = frame_samples(len(traj), frames)
    fig, ax = plt.subplots(figsize=(7, 3.5))
    reach = max(1.2 * p.gap, np.abs(run.centre_line[:, :, 1]).max() + 0.02)

    def update(k):
        i = picks[k]
        ax.cla()
        line = run.centre_line[i]
        centre = line[:, 0].mean()
        window = (centre - 2 * p.length, centre + 2 * p.length)
        _vortices(ax, run, traj.time[i], window)
        ax.plot(line[:, 0], line[:, 1], color="k", lw=2.5)
        ax.plot(run.centre_line[: i + 1, 0, 0], run.centre_line[: i + 1, 0, 1], color="tab:green", lw=0.8)
        ax.set_xlim(*window)
        ax.set_ylim(-reach, reach)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_title(f"t = {traj.time[i]:.3f} s")

    return save_animation(fig, update, len(picks), path, fps)
