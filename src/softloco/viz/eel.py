"""Figures and animation of the swimming eel (:mod:`softloco.scenarios.eel_swimming`)."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from softloco.viz.animation import frame_samples, save_animation, save_figure  # noqa: E402

POWER_TERMS = (("actuation", "actuation"), ("wake", "shed into the wake"),
               ("internal", "internal damping"), ("drag", "resistive drag"))



def _swimming_frame(run):
    """(heading (3,), lateral (3,)) unit vectors of the last cycle's travel of the centre of
    mass (the run's own x axis when it did not move)."""
    p, time, com = run.parameters, run.trajectory.time, run.centre_of_mass
    first = int(np.searchsorted(time, time[-1] - p.period - 1e-9))
    travel = com[-1] - com[first]
    norm = np.linalg.norm(travel)
    heading = travel / norm if norm > 0 else np.array([-1.0, 0.0, 0.0])
    return heading, np.cross([0.0, 0.0, 1.0], heading)


def plot_midlines(run, path, count=10):
    """The midline over the last cycle, ``count`` instants, in the frame swimming with the
    centre of mass (head to the left)."""
    p, time = run.parameters, run.trajectory.time
    heading, lateral = _swimming_frame(run)
    start = max(time[0], time[-1] - p.period)
    fig, ax = plt.subplots(figsize=(7, 3), constrained_layout=True)
    colours = plt.cm.viridis(np.linspace(0, 1, count))
    for colour, t in zip(colours, np.linspace(start, time[-1], count, endpoint=False),
                         strict=True):
        i = int(np.argmin(np.abs(time - t)))
        line = run.midline[i] - run.centre_of_mass[i]
        ax.plot(line @ heading, line @ lateral, color=colour, lw=1.5)
    ax.set_aspect("equal")
    ax.invert_xaxis()
    ax.set_xlabel("along the swimming direction [m] (head first, to the left)")
    ax.set_ylabel("lateral [m]")
    ax.set_title(f"Midlines over the last cycle ({count} instants, T = {p.period:.3g} s)")
    return save_figure(fig, path)


def plot_speed(run, path):
    """Forward speed of the centre of mass against time: instantaneous and cycle-averaged,
    with the wave speed V."""
    p, time, com = run.parameters, run.trajectory.time, run.centre_of_mass
    heading, _ = _swimming_frame(run)
    velocity = run.trajectory.spatial_momentum[:, :3] / run.model.total_mass
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    ax.plot(time, velocity @ heading, lw=0.8, label="instantaneous")
    ends = np.arange(p.period, time[-1] + 1e-9, p.period)
    if ends.size:
        at = [int(np.argmin(np.abs(time - t))) for t in np.concatenate(([0.0], ends))]
        mean = [(com[b] - com[a]) @ heading / (time[b] - time[a])
                for a, b in zip(at[:-1], at[1:], strict=True)]
        ax.stairs(mean, time[at], baseline=None, lw=2, label="mean over each cycle")
    ax.axhline(p.wave_speed, color="0.5", ls="--", lw=0.8, label="wave speed V")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("forward speed [m/s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"Swimming from rest: U = {run.metrics['speed_m_s']:.3g} m/s, "
                 f"U/V = {run.metrics['slip_U_over_V']:.3g}")
    return save_figure(fig, path)


def plot_power(run, path):
    """The power split against time (actuation, wake, internal and drag dissipation) and the
    last cycle's means."""
    time, power, m = run.trajectory.time, run.power, run.metrics
    fig, (ax_t, ax_bar) = plt.subplots(1, 2, figsize=(10, 4), width_ratios=(3, 1),
                                       constrained_layout=True)
    for key, label in POWER_TERMS:
        if np.any(power[key]):
            ax_t.plot(time, power[key], lw=0.8, label=label)
    ax_t.set_xlabel("time [s]")
    ax_t.set_ylabel("power [W]")
    ax_t.grid(alpha=0.3)
    ax_t.legend(fontsize=8)
    ax_t.set_title("Power split")
    keys = ("mean_actuation_power_W", "mean_wake_power_W", "mean_internal_dissipation_W",
            "mean_drag_dissipation_W", "stored_energy_rate_W")
    ax_bar.bar(range(len(keys)), [m[key] for key in keys],
               color=["tab:blue", "tab:orange", "tab:green", "tab:red", "0.5"])
    ax_bar.set_xticks(range(len(keys)), ["actuation", "wake", "internal", "drag", "dE/dt"],
                      rotation=45)
    ax_bar.set_title("Means, last cycle [W]")
    return save_figure(fig, path)


def write_figures(run, folder):
    """The three figures into ``folder``; returns their paths."""
    return [plot_midlines(run, folder / "eel_midlines.png"),
            plot_speed(run, folder / "eel_speed.png"),
            plot_power(run, folder / "eel_power.png")]


def animate(run, path, frames=120, fps=20):
    """The eel in the plane, its nose's path behind it; returns the path written."""
    traj, p = run.trajectory, run.parameters
    picks = frame_samples(len(traj), frames)
    lo, hi = run.midline.min(axis=(0, 1)), run.midline.max(axis=(0, 1))
    fig, ax = plt.subplots(figsize=(8, 3.5))

    def update(k):
        i = picks[k]
        ax.cla()
        ax.plot(run.midline[: i + 1, 0, 0], run.midline[: i + 1, 0, 1], color="tab:green",
                lw=0.8)
        ax.plot(run.midline[i, :, 0], run.midline[i, :, 1], color="k", lw=2.5)
        ax.plot(*run.midline[i, 0, :2], "o", color="k", ms=3)
        ax.set_xlim(lo[0] - 0.2 * p.length, hi[0] + 0.2 * p.length)
        ax.set_ylim(lo[1] - 0.2 * p.length, hi[1] + 0.2 * p.length)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_title(f"t = {traj.time[i]:.3f} s")

    return save_animation(fig, update, len(picks), path, fps)
