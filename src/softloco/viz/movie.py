"""Animation of any stored run (``softloco animate``): the meshes of its
:class:`~softloco.viz.scene.RunScene` drawn in 3-D with Matplotlib, the view following the
base, written as MP4 (or GIF) by :func:`~softloco.viz.animation.save_animation`."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from softloco.viz.animation import save_animation  # noqa: E402
from softloco.viz.scene import COLORS  # noqa: E402


def _rgb(color):
    return tuple(c / 255 for c in color)


def _draw(ax, scene, k):
    """The meshes and the flow of ``scene`` at frame k on the 3-D axes ``ax``."""
    meshes = [(s.world(k), s.faces, s.color, 1.0) for s in scene.solids]
    meshes += [(d.vertices[k], d.faces, d.color, d.opacity) for d in scene.deforming]
    for vertices, faces, color, opacity in meshes:
        ax.add_collection3d(Poly3DCollection(vertices[faces], facecolors=_rgb(color),
                                             linewidths=0.0, alpha=opacity, shade=True))
    if scene.vortices is not None:
        v = scene.vortices
        ax.scatter(*v.positions[k].T, c=v.colors / 255, s=12)
    if scene.arrows is not None:
        a = scene.arrows
        ax.quiver(*a.starts[k].T, *(a.ends[k] - a.starts[k]).T, color=_rgb(COLORS["flow"]),
                  arrow_length_ratio=0.3)


def animate_scene(scene, path, fps=20):
    """Write every frame of ``scene`` to ``path`` (suffix set to .mp4, or .gif without
    ffmpeg) at ``fps`` frames per second; returns the path written."""
    fig = plt.figure(figsize=(7, 5.6))
    ax = fig.add_subplot(projection="3d")
    reach = 0.75 * scene.size()

    def update(k):
        ax.cla()
        _draw(ax, scene, k)
        centre = scene.base[k, :3, 3]
        ax.plot(*scene.base[: k + 1, :3, 3].T, color="tab:red", lw=0.8)
        for set_limits, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, strict=True):
            set_limits(c - reach, c + reach)
        ax.set_box_aspect((1, 1, 1))
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.set_title(f"{scene.name}   t = {scene.time[k]:.4f} s")

    return save_animation(fig, update, scene.frames, path, fps)


def animate_result(result, path, frames=100, fps=20):
    """Animate the result file (or trajectory) ``result`` at ``frames`` evenly spaced samples
    into ``path``; returns the path written (.mp4 or .gif)."""
    from softloco.viz.viewer import load_scenes

    scene, = load_scenes([result], frames=frames)
    return animate_scene(scene, path, fps)

