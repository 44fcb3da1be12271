"""Plots of conserved quantities over a run."""

from softloco.viz.animation import plt, save_figure


def plot_invariants(times, momentum, energy, path):
    """Plot the drift of spatial momentum (n, 6) and energy (n,) against time (n,) s to ``path``."""
    fig, (ax_h, ax_e) = plt.subplots(2, 1, sharex=True, figsize=(7, 5), constrained_layout=True)
    labels = ["p_x", "p_y", "p_z", "L_x", "L_y", "L_z"]
    for k in range(6):
        ax_h.plot(times, momentum[:, k] - momentum[0, k], label=labels[k])
    ax_h.set_ylabel("h(t) - h(0)  [SI]")
    ax_h.legend(ncol=6, fontsize=8)
    ax_h.set_title("Spatial momentum drift (world frame)")
    ax_e.plot(times, (energy - energy[0]) / energy[0])
    ax_e.set_ylabel("(E(t) - E(0)) / E(0)")
    ax_e.set_xlabel("time [s]")
    ax_e.set_title("Kinetic energy drift")
    return save_figure(fig, path)


def plot_overview(trajectory, path):
    """Plot the base position (m, world frame) and the kinetic, gravity and elastic energies
    (J) of ``trajectory`` against time (s) to ``path``: the figure of any run."""
    fig, (ax_p, ax_e) = plt.subplots(2, 1, sharex=True, figsize=(7, 5), constrained_layout=True)
    time = trajectory.time
    for k, axis in enumerate("xyz"):
        ax_p.plot(time, trajectory.base_pose[:, k, 3], label=axis)
    ax_p.set_ylabel("base position [m]")
    ax_p.legend(ncol=3, fontsize=8)
    for name in ("kinetic_energy", "potential_energy", "elastic_energy"):
        ax_e.plot(time, getattr(trajectory, name), label=name.split("_")[0])
    ax_e.set_ylabel("energy [J]")
    ax_e.set_xlabel("time [s]")
    ax_e.legend(ncol=3, fontsize=8)
    return save_figure(fig, path)
