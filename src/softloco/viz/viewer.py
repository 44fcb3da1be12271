"""The 3-D browser viewer of stored runs (``softloco view``), on viser: a web server in this
process and a browser client (docs/viewer.md).

Each run is a :class:`~softloco.viz.scene.RunScene` under its own scene node ``/run<i>``;
several runs stand side by side along the world y axis, one model size and a half apart. The
control panel has a timeline (time slider, play / pause, speed in simulated seconds per
second, loop) and a follow-the-base camera that keeps the first run's base at the centre of
the view. :func:`export` records the same scene, frame by frame, into one HTML page with
viser's client build and the recording inline: it plays offline, in any browser.
"""

import contextlib
import io
import re
import threading
import time
from pathlib import Path

import numpy as np

from softloco.errors import SoftlocoError, field_error
from softloco.viz.scene import COLORS, MAX_FRAMES, RunScene, run_scene

#: wall seconds between two frames while playing
TICK = 1.0 / 30.0
#: the time a run takes to play at the default speed, s
PLAYBACK = 10.0


def load_scenes(items, frames=MAX_FRAMES):
    """The :class:`RunScene` of each of ``items``: result-file paths, trajectories (with
    their model) or scenes already made (:func:`~softloco.viz.scene.run_scene`, e.g. with
    the loads of a run of one's own); a file that is missing, truncated or not a result is a
    :class:`SoftlocoError` naming it."""
    from softloco.integrate.trajectory import Trajectory
    from softloco.io.results import load_result

    if isinstance(items, str | Path | Trajectory | RunScene):
        items = [items]
    scenes = []
    for k, item in enumerate(items):
        if isinstance(item, RunScene):
            scenes.append(item)
            continue
        trajectory = item if isinstance(item, Trajectory) else load_result(item)
        name = Path(item).name if not isinstance(item, Trajectory) else f"run {k}"
        scenes.append(run_scene(trajectory, name, frames))
    if not scenes:
        raise field_error(SoftlocoError, "results", list(items), "names no result to show")
    return scenes


def default_speed(scenes):
    """Simulated seconds per wall second that play the longest run in :data:`PLAYBACK` s,
    rounded to one significant digit."""
    duration = max(float(s.time[-1] - s.time[0]) for s in scenes)
    return float(f"{duration / PLAYBACK:.1g}") if duration > 0.0 else 1.0


def _node(text):
    """A scene-tree name made of ``text`` (letters, digits, ``_``, ``.``, ``-``)."""
    return re.sub(r"[^A-Za-z0-9_.-]", "_", text)


def _wxyz(rotation):
    """The unit quaternion (w, x, y, z) of a rotation matrix (3, 3)."""
    import viser.transforms as tf

    return tf.SO3.from_matrix(rotation).wxyz


class Viewer:
    """A viser server drawing ``scenes`` (RunScene list) side by side, with its timeline.

    ``port`` is the one asked for; if it is taken the next free one is used
    (:attr:`port`). ``host`` "127.0.0.1" serves this machine only, "0.0.0.0" the network.
    """

    def __init__(self, scenes, port=8080, host="127.0.0.1", speed=None):
        import viser

        self.scenes = list(scenes)
        with contextlib.redirect_stdout(io.StringIO()):      # viser's banner: we say where
            self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.port = self.server.get_port()
        self.server.scene.set_up_direction("+z")
        self.offsets = self._offsets()
        self._updates, self._roots = [], []
        for k, scene in enumerate(self.scenes):
            self._add_scene(k, scene)
        self._frame_camera()
        self.time = float(min(s.time[0] for s in self.scenes))
        self.end = float(max(s.time[-1] for s in self.scenes))
        self._lock = threading.RLock()
        self._stop = threading.Event()
        self._ticking = False               # True while show() moves the slider
        self._add_controls(default_speed(self.scenes) if speed is None else speed)
        self.show(self.time)

    # scene ---------------------------------------------------------------------------------

    def _offsets(self):
        """World offsets (n, 3) of the runs: side by side along y, 1.5 model sizes apart."""
        step = 1.5 * max(scene.size() for scene in self.scenes)
        return np.array([[0.0, k * step, 0.0] for k in range(len(self.scenes))])

    def _add_scene(self, k, scene):
        add, root = self.server.scene, f"/run{k}"
        self._roots.append(add.add_frame(root, show_axes=False, position=self.offsets[k]))
        above = np.array([0.0, 0.0, 0.8 * scene.size()])
        label = add.add_label(f"{root}/label", scene.name, position=scene.base[0, :3, 3] + above)
        self._updates.append((k, lambda i: setattr(label, "position",
                                                   scene.base[i, :3, 3] + above)))
        for solid in scene.solids:
            frame = add.add_frame(f"{root}/{_node(solid.name)}", show_axes=False)
            add.add_mesh_simple(f"{root}/{_node(solid.name)}/mesh", solid.vertices,
                                solid.faces, color=solid.color, side="double")
            self._updates.append((k, lambda i, f=frame, s=solid: self._place(f, s.poses[i])))
        for mesh in scene.deforming:
            handle = add.add_mesh_simple(f"{root}/{_node(mesh.name)}", mesh.vertices[0],
                                         mesh.faces, color=mesh.color, opacity=mesh.opacity,
                                         side="double")
            self._updates.append((k, lambda i, h=handle, m=mesh: setattr(
                h, "vertices", m.vertices[i].astype(np.float32))))
        self._add_flow(k, scene, root)

    def _add_flow(self, k, scene, root):
        add = self.server.scene
        if scene.vortices is not None:
            v = scene.vortices
            handle = add.add_point_cloud(f"{root}/vortices", v.positions[0], v.colors,
                                         point_size=v.radius, point_shape="circle",
                                         precision="float32")
            self._updates.append((k, lambda i, h=handle: setattr(
                h, "points", v.positions[i].astype(np.float32))))
        if scene.arrows is not None:
            a = scene.arrows
            size = 0.02 * scene.size()
            handle = add.add_arrows(f"{root}/flow", np.stack((a.starts[0], a.ends[0]), axis=1),
                                    COLORS["flow"], shaft_radius=0.3 * size, head_radius=size,
                                    head_length=2 * size)
            self._updates.append((k, lambda i, h=handle: setattr(
                h, "points", np.stack((a.starts[i], a.ends[i]), axis=1).astype(np.float32))))

    @staticmethod
    def _place(handle, pose):
        handle.position = pose[:3, 3]
        handle.wxyz = _wxyz(pose[:3, :3])

    def _frame_camera(self):
        """Initial camera: looking at the middle of all runs from the side and above."""
        corners = np.array([np.array(s.bounds()) + o for s, o in zip(self.scenes, self.offsets,
                                                                       strict=True)])
        lower, upper = corners[:, 0].min(axis=0), corners[:, 1].max(axis=0)
        centre = np.mean([s.base[0, :3, 3] + o for s, o in zip(self.scenes, self.offsets,
                                                                 strict=True)], axis=0)
        reach = max(float((upper - lower).max()), 1e-3)
        self.server.initial_camera.look_at = centre
        self.server.initial_camera.position = centre + reach * np.array([1.2, -1.6, 0.9])
        self.server.scene.add_grid("/grid", width=4 * reach, height=4 * reach,
                                   cell_size=reach / 10, section_size=reach / 2,
                                   position=(centre[0], centre[1], lower[2]))

    def frame_index(self, k, t):
        """Index of the frame of run k shown at time t (s): the last at or before t."""
        time = self.scenes[k].time
        return int(np.clip(np.searchsorted(time, t, side="right") - 1, 0, time.size - 1))

    def show(self, t):
        """Draw every run at time ``t`` (s)."""
        with self._lock:                        # the playing thread and the slider's callbacks
            self.time = float(t)
            if getattr(self, "slider", None) is not None and self.slider.value != self.time:
                self._ticking = True            # the slider follows without calling back
                self.slider.value = min(max(self.time, self.slider.min), self.slider.max)
                self._ticking = False
            indices = [self.frame_index(k, t) for k in range(len(self.scenes))]
            with self.server.atomic():
                for k, update in self._updates:
                    update(indices[k])
            if getattr(self, "follow", None) is not None and self.follow.value:
                self._follow(indices[0])

    def _follow(self, i):
        """Move every client's camera with the first run's base, keeping its offset."""
        target = self.scenes[0].base[i, :3, 3] + self.offsets[0]
        for client in self.server.get_clients().values():
            with client.atomic():
                shift = target - client.camera.look_at
                client.camera.position = client.camera.position + shift
                client.camera.look_at = target

    def body_positions(self, t=None):
        """``{run/body: world position (3,)}`` of every rigid body's frame at time t (s, default
        the time shown): what the scene draws, offsets included."""
        t = self.time if t is None else t
        out = {}
        for k, scene in enumerate(self.scenes):
            i = self.frame_index(k, t)
            for solid in scene.solids:
                out[f"run{k}/{solid.name}"] = solid.poses[i, :3, 3] + self.offsets[k]
        return out

    def node_count(self):
        """Number of drawn meshes, point clouds and arrow sets (the model and its flow; the
        runs' labels not counted)."""
        return len(self._updates) - len(self.scenes)

    def set_visible(self, visible):
        """Show or hide every run (the grid stays)."""
        for root in self._roots:
            root.visible = visible

    # controls ------------------------------------------------------------------------------

    def _add_controls(self, speed):
        gui = self.server.gui
        span = max(self.end - self.time, 1e-9)
        with gui.add_folder("Timeline"):
            self.slider = gui.add_slider("time (s)", min=self.time, max=self.end,
                                         step=span / 1000, initial_value=self.time)
            self.playing = gui.add_checkbox("play", initial_value=False)
            self.speed = gui.add_number("speed (sim s / s)", initial_value=float(speed),
                                        min=1e-6, max=1e6, step=float(speed) / 10)
            self.loop = gui.add_checkbox("loop", initial_value=True)
            self.follow = gui.add_checkbox("follow the base", initial_value=False)
        self.slider.on_update(lambda _: None if self._ticking else self.show(self.slider.value))
        self._thread = threading.Thread(target=self._play, daemon=True)
        self._thread.start()

    def _play(self):
        """Advance the time while 'play' is ticked (a background thread)."""
        last = time.monotonic()
        while not self._stop.wait(TICK):
            now = time.monotonic()
            if self.playing.value:
                t = self.time + (now - last) * max(float(self.speed.value), 0.0)
                if t > self.end:
                    t = self.slider.min if self.loop.value else self.end
                    self.playing.value = bool(self.loop.value)
                self.show(t)
            last = now

    def close(self):
        """Stop the playing thread and the server (viser's closing line not printed)."""
        self._stop.set()
        self._thread.join()
        with contextlib.redirect_stdout(io.StringIO()):
            self.server.stop()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # export --------------------------------------------------------------------------------

    def recording(self, speed=None):
        """The HTML page (str) replaying every frame in real time divided by ``speed``
        (simulated s per s, default :func:`default_speed`); self-contained: viser's client
        build and the recording are inline, nothing is fetched."""
        speed = default_speed(self.scenes) if speed is None else float(speed)
        times = np.unique(np.concatenate([s.time for s in self.scenes]))
        serializer = self.server.get_scene_serializer()
        for previous, t in zip(times[:-1], times[1:], strict=True):
            self.show(t)
            serializer.insert_sleep(float(t - previous) / speed)
        serializer.insert_sleep(1.0)
        return serializer.as_html()


def view(results, port=8080, host="127.0.0.1", speed=None, block=True):
    """Show stored runs in the browser: ``results`` a result-file path, a trajectory, or a list
    of them (side by side). Prints the address; with ``block`` serves until Ctrl-C, else
    returns the :class:`Viewer` (``viewer.close()`` stops it)."""
    viewer = Viewer(load_scenes(results), port=port, host=host, speed=speed)
    if viewer.port != port:
        print(f"softloco: port {port} is in use; serving on the next free port, {viewer.port}")
    print(f"softloco: viewer at http://{'localhost' if host in ('127.0.0.1', '0.0.0.0') else host}"
          f":{viewer.port} (Ctrl-C stops it)", flush=True)
    if not block:
        return viewer
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        pass
    finally:
        viewer.close()
    return None


def export(results, path, speed=None):
    """Write the recording of ``results`` (as :func:`view`) to ``path``: an ``.html`` file, or
    else a folder (created) holding ``index.html``; returns the file written."""
    path = Path(path)
    target = path if path.suffix.lower() in (".html", ".htm") else path / "index.html"
    scenes = load_scenes(results)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise field_error(SoftlocoError, "--export", str(path),
                          f"the folder cannot be created ({error.strerror})") from None
    with Viewer(scenes, port=0, speed=speed) as viewer:
        page = viewer.recording(speed)
    try:
        target.write_text(page, encoding="utf-8")
    except OSError as error:
        raise field_error(SoftlocoError, "--export", str(path),
                          f"cannot be written ({error.strerror})") from None
    return target
