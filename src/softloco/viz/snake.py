"""Figures and animation of the continuum snake (:mod:`softloco.scenarios.continuum_snake`):
its velocities as PyElastica's post-processing plots them, top views of its body, and an
animation seen from above (the ground plane is (z, x))."""

from softloco.bodies.readout import beam_shape_series
from softloco.scenarios.continuum_snake import BEAM, PERIOD, projected_velocity
from softloco.viz.animation import frame_samples, plt, save_animation, save_figure


def _centrelines(run):
    """(ns, n, 3): the body's nodes at every sample, world (m)."""
    _, frames = beam_shape_series(run.spec.model, run.trajectory, BEAM)
    return frames[:, :, :3, 3]



def plot_velocity(run, path):
    """Forward, lateral (projected on the direction of travel) and normal velocities of the
    centre of mass against t / T."""
    forward, lateral, _, _ = projected_velocity(run.trajectory.time, run.com_position,
                                                run.com_velocity, PERIOD)
    t = run.trajectory.time / PERIOD
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t, forward[:, 2], "r-", label="forward (z)")
    ax.plot(t, lateral[:, 0], "b-", label="lateral (x)")
    ax.plot(t, run.com_velocity[:, 1], "k-", label="normal (y)")
    ax.set_xlabel("t / T")
    ax.set_ylabel("centre-of-mass velocity (m/s)")
    ax.grid(True)
    ax.legend()
    fig.tight_layout()
    return save_figure(fig, path)


def plot_snapshots(run, path, count=8):
    """Top views of the body at ``count`` instants, and the centre of mass's path."""
    nodes = _centrelines(run)
    fig, ax = plt.subplots(figsize=(7, 5))
    for k in frame_samples(len(nodes), count):
        ax.plot(nodes[k, :, 2], nodes[k, :, 0], "-",
                label=f"t = {run.trajectory.time[k]:.1f} s")
    ax.plot(run.com_position[:, 2], run.com_position[:, 0], "k--", label="centre of mass")
    ax.set_xlabel("z (m)")
    ax.set_ylabel("x (m)")
    ax.set_aspect("equal")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return save_figure(fig, path)


def write_figures(run, folder):
    """The velocity plot and the top views, as PNG files in ``folder``; returns their paths.
    The velocity plot needs the direction of travel of PyElastica's post-processing: a run
    shorter than its three periods has the top views only (its metrics say None)."""
    paths = []
    if run.metrics["mean_forward_velocity_m_s"] is not None:
        paths.append(plot_velocity(run, folder / "continuum_snake_velocity.png"))
    return paths + [plot_snapshots(run, folder / "continuum_snake_snapshots.png")]


def animate(run, path, frames=120, fps=20):
    """The body seen from above, ``frames`` frames; returns the path written."""
    nodes = _centrelines(run)
    picks = frame_samples(len(nodes), frames)
    fig, ax = plt.subplots(figsize=(7, 4))
    z, x = nodes[:, :, 2], nodes[:, :, 0]
    margin = 0.1
    ax.set_xlim(z.min() - margin, z.max() + margin)
    ax.set_ylim(x.min() - margin, x.max() + margin)
    ax.set_aspect("equal")
    ax.set_xlabel("z (m)")
    ax.set_ylabel("x (m)")
    line, = ax.plot([], [], "g-", lw=3)
    title = ax.set_title("")

    def update(k):
        i = picks[k]
        line.set_data(z[i], x[i])
        title.set_text(f"t = {run.trajectory.time[i]:.2f} s")

    return save_animation(fig, update, len(picks), path, fps)
