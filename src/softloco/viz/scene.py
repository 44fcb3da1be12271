"""What a stored run looks like in 3-D, frame by frame: triangle meshes of its model and
markers of its flow, in world coordinates (m), for the browser viewer (:mod:`.viewer`) and the
animations (:mod:`.movie`).

- A rigid body is drawn as its URDF visual geometry when the run's model file gives one
  (:mod:`.urdf_visuals`), else as the line of sections of its material points
  (``ElongatedBody`` with a section), else as its *inertia ellipsoid*: the uniform solid
  ellipsoid of the body's mass and rotational inertia, semi-axes
  ``a_k^2 = 5 (I_1 + I_2 + I_3 - 2 I_k) / (2 m)`` along the principal axes, centred at its
  centre of mass (exactly the body for an ellipsoid such as the MAV's thorax).
- A beam of either discretization is a tube following the section frames of
  :func:`~softloco.bodies.readout.beam_shape_series` (the one readout of section poses): an
  elliptic cross-section of half-width ``a(X)`` along n and half-height ``b(X)`` along a.
- A wing (the line of a ``QuasiSteadyAerodynamics`` load) is the surface between its leading
  edge, the section origins, and its trailing edge ``p + c(X) R d`` (chord c, chord direction
  d in the section axes).
- A Karman vortex street is drawn as its vortices (counter-clockwise red, clockwise blue);
  any other flow as arrows of its velocity on a grid around the base.
"""

from dataclasses import dataclass, replace

import numpy as np

from softloco.bodies.readout import beam_shape_series
from softloco.dynamics.kinematics import forward_kinematics
from softloco.errors import SoftlocoError, field_error
from softloco.integrate.trajectory import SERIES

#: colours (RGB 0-255) of the kinds of shapes
COLORS = {"body": (150, 160, 175), "beam": (230, 140, 60), "wing": (70, 130, 220),
          "ccw": (215, 50, 40), "cw": (40, 90, 215), "flow": (40, 160, 90)}
#: the most frames a scene holds (longer runs are sampled evenly)
MAX_FRAMES = 1000
#: points around a tube's section
SIDES = 16


@dataclass(frozen=True)
class Solid:
    """A rigid mesh moving with a body: ``vertices`` (nv, 3) in the body frame (m), ``faces``
    (nf, 3) int, world ``poses`` (nk, 4, 4) of the body at the frames, RGB ``color``, the
    ``body``'s name."""

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    poses: np.ndarray
    color: tuple
    body: str

    def world(self, k):
        """The vertices (nv, 3) in the world frame at frame k (m)."""
        return (self.poses[k, :3, :3] @ self.vertices.T).T + self.poses[k, :3, 3]


@dataclass(frozen=True)
class Deforming:
    """A mesh that deforms (a tube, a wing): world ``vertices`` (nk, nv, 3) at each frame (m),
    ``faces`` (nf, 3) int, RGB ``color``, ``opacity``."""

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    color: tuple
    opacity: float = 1.0


@dataclass(frozen=True)
class Markers:
    """Vortices: world ``positions`` (nk, m, 3) at each frame (m), RGB ``colors`` (m, 3),
    ``radius`` (m) of their cores."""

    positions: np.ndarray
    colors: np.ndarray
    radius: float


@dataclass(frozen=True)
class Arrows:
    """Flow velocity arrows: world ``starts`` and ``ends`` (nk, m, 3) at each frame (m)."""

    starts: np.ndarray
    ends: np.ndarray


@dataclass(frozen=True)
class RunScene:
    """The scene of one run at ``nk`` frames: ``time`` (nk,) s, ``base`` (nk, 4, 4) world pose
    of the reference body, the ``solids``, ``deforming`` meshes, ``vortices`` (Markers or
    None) and ``arrows`` (Arrows or None); ``name`` labels the run."""

    name: str
    time: np.ndarray
    base: np.ndarray
    solids: tuple
    deforming: tuple
    vortices: object = None
    arrows: object = None

    @property
    def frames(self):
        return self.time.size

    def world_vertices(self, k):
        """All mesh vertices (n, 3), world frame, at frame k."""
        return np.concatenate([s.world(k) for s in self.solids]
                              + [d.vertices[k] for d in self.deforming])

    def bounds(self):
        """(lower (3,), upper (3,)) world corners of the box holding every mesh at every frame."""
        points = np.concatenate([self.world_vertices(k) for k in
                                 np.unique(np.linspace(0, self.frames - 1, 20).astype(int))])
        return points.min(axis=0), points.max(axis=0)

    def size(self):
        """The largest extent (m) of the model at its first frame (at least 1 mm)."""
        points = self.world_vertices(0)
        return max(float(np.ptp(points, axis=0).max()), 1e-3)


def run_scene(trajectory, name="run", frames=MAX_FRAMES, loads=None):
    """The :class:`RunScene` of ``trajectory`` (its ``model`` required) at ``frames`` evenly
    spaced samples at most; ``loads`` the run's loads (default: rebuilt from the metadata,
    :func:`~softloco.viz.environment.run_loads`)."""
    from softloco.viz.environment import run_loads
    from softloco.viz.urdf_visuals import urdf_solids

    model = trajectory.model
    if model is None:
        raise field_error(SoftlocoError, "result", name,
                          "carries no model (it could not be described when it was written): "
                          "there is nothing to draw")
    if len(trajectory) == 0:
        raise field_error(SoftlocoError, "result", name, "holds no sample")
    picks = np.unique(np.linspace(0, len(trajectory) - 1, min(frames, len(trajectory))).astype(int))
    sub = _subsample(trajectory, picks)
    loads = run_loads(trajectory) if loads is None else list(loads)
    poses = np.stack([forward_kinematics(model, sub.state(i)).body_pose for i in range(len(sub))])
    visuals = urdf_solids(trajectory, poses)
    drawn = {solid.body for solid in visuals} | _deforming_bodies(model)
    deforming = [_tube(model, sub, poses, beam) for beam in _lines(model)]
    deforming += [_wing(model, sub, poses, load, wing) for load in loads
                  if hasattr(load, "chord_direction") for wing in load.wings]
    solids = visuals + [_ellipsoid(model, j, poses) for j in range(model.nb)
                        if model.body_names[j] not in drawn]
    scene = RunScene(name, sub.time.copy(), sub.base_pose.copy(), tuple(solids), tuple(deforming))
    return _with_flow(scene, loads)


def _subsample(trajectory, picks):
    """``trajectory`` at the samples ``picks`` (its series and load reports)."""
    series = {name: getattr(trajectory, name)[picks] for name in SERIES}
    reports = {name: array[picks] for name, array in trajectory.load_reports.items()}
    return replace(trajectory, **series, load_reports=reports)


def _lines(model):
    """Names of the lines drawn as tubes: the beams of both discretizations and the rigid
    bodies whose material points are an ``ElongatedBody`` with a section."""
    beams = list(model.beams) + [model.body_names[j] for j in model.modal_bodies]
    rigid = [name for name, points in model.point_sets.items()
             if points.points.kind == "rigid" and points.points.section is not None
             and points.points.length is not None]
    return beams + rigid


def _deforming_bodies(model):
    """Bodies drawn by a tube (segments of beams, modal bodies, rigid lines with sections)."""
    names = {name for layout in model.beams.values() for name in layout.segment_bodies}
    names |= {model.body_names[j] for j in model.modal_bodies}
    return names | set(_lines(model))


def _line_frames(model, sub, poses, name, X):
    """World frames (nk, n, 4, 4) of the sections at abscissae X (n,) of the beam or rigid
    line ``name``."""
    if name in model.beams or name in {model.body_names[j] for j in model.modal_bodies}:
        return beam_shape_series(model, sub, name, X)[1]
    points = model.point_set(name).points
    origin = points.placement[0].copy()     # the section at X = 0, body frame
    origin[:3, 3] -= points.abscissa[0] * origin[:3, 0]
    local = np.tile(origin, (X.size, 1, 1))
    local[:, :3, 3] += X[:, None] * origin[:3, 0]
    j = model.body_index(points.bodies[0])
    return poses[:, j][:, None] @ local[None]


def _line_length(model, name):
    return float(model.point_set(name).points.length)


def _tube(model, sub, poses, name):
    """The tube of the line ``name``: :data:`SIDES` points around each of 41 sections (or each
    node of a finer geometrically exact beam)."""
    length = _line_length(model, name)
    X = np.linspace(0.0, length, 41)
    if name in model.beams:
        layout = model.beams[name]
        nodes = np.append(np.arange(len(layout.segment_bodies)) * layout.h, length)
        X = nodes if nodes.size > X.size else X
    section = model.point_set(name).points.section.properties(X)
    frames = _line_frames(model, sub, poses, name, X)
    vertices, faces = tube_mesh(frames, section.half_width, section.half_height)
    return Deforming(name, vertices, faces, COLORS["beam"])


def _wing(model, sub, poses, load, wing):
    """The surface of ``wing`` of the aerodynamic ``load``, leading edge to trailing edge."""
    X = np.linspace(0.0, _line_length(model, wing), 25)
    chord = load.chord if load.chord is not None else model.point_set(wing).points.chord
    c = np.asarray(chord(X), dtype=float) if callable(chord) else np.full(X.size, float(chord))
    frames = _line_frames(model, sub, poses, wing, X)
    leading = frames[:, :, :3, 3]
    trailing = leading + (frames[:, :, :3, :3] @ load.chord_direction) * c[:, None]
    vertices = np.concatenate((leading, trailing), axis=1)
    n = X.size
    k = np.arange(n - 1)
    faces = np.concatenate((np.column_stack((k, k + 1, n + k)),
                            np.column_stack((k + 1, n + k + 1, n + k))))
    return Deforming(f"{wing} (wing)", vertices, faces, COLORS["wing"], opacity=0.8)


def tube_mesh(frames, half_width, half_height, sides=SIDES):
    """Vertices (nk, n sides + 2, 3) and faces (outward) of the tube through the section
    frames (nk, n, 4, 4) with elliptic sections of half-widths (n,) along n and half-heights
    (n,) along a (m), closed at both ends."""
    theta = 2 * np.pi * np.arange(sides) / sides
    n_axis, a_axis = frames[..., :3, 1], frames[..., :3, 2]
    centre = frames[..., :3, 3]
    ring = (centre[:, :, None] + (half_width[:, None] * np.cos(theta))[None, :, :, None]
            * n_axis[:, :, None] + (half_height[:, None] * np.sin(theta))[None, :, :, None]
            * a_axis[:, :, None])
    count = frames.shape[1]
    vertices = np.concatenate((ring.reshape(frames.shape[0], -1, 3), centre[:, [0, -1]]), axis=1)
    i, j = np.meshgrid(np.arange(count - 1), np.arange(sides), indexing="ij")
    a, b = i * sides + j, i * sides + (j + 1) % sides
    faces = [np.column_stack((a.ravel(), (b + sides).ravel(), (a + sides).ravel())),
             np.column_stack((a.ravel(), b.ravel(), (b + sides).ravel()))]
    j = np.arange(sides)
    first, last = count * sides, count * sides + 1
    faces += [np.column_stack((np.full(sides, first), (j + 1) % sides, j)),
              np.column_stack((np.full(sides, last), (count - 1) * sides + j,
                               (count - 1) * sides + (j + 1) % sides))]
    return vertices, np.concatenate(faces).astype(np.int32)


def ellipsoid_mesh(semi_axes, rotation=None, centre=None, rings=10, sides=SIDES):
    """Vertices (n, 3) and faces (outward) of the ellipsoid of ``semi_axes`` (3,) m along the
    columns of ``rotation`` (3, 3, identity by default), centred at ``centre`` (3,) m (the
    origin by default)."""
    rotation = np.eye(3) if rotation is None else rotation
    centre = np.zeros(3) if centre is None else centre
    polar = np.linspace(0.0, np.pi, rings + 1)[1:-1]
    azimuth = 2 * np.pi * np.arange(sides) / sides
    p, a = np.meshgrid(polar, azimuth, indexing="ij")
    unit = np.column_stack((np.sin(p).ravel() * np.cos(a).ravel(),
                            np.sin(p).ravel() * np.sin(a).ravel(), np.cos(p).ravel()))
    unit = np.concatenate((unit, [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]))
    vertices = (rotation @ (unit * semi_axes).T).T + centre
    i, j = np.meshgrid(np.arange(rings - 2), np.arange(sides), indexing="ij")
    a0, b0 = i * sides + j, i * sides + (j + 1) % sides
    faces = [np.column_stack((a0.ravel(), b0.ravel(), (b0 + sides).ravel())),
             np.column_stack((a0.ravel(), (b0 + sides).ravel(), (a0 + sides).ravel()))]
    j = np.arange(sides)
    top, bottom, last = len(unit) - 2, len(unit) - 1, (rings - 2) * sides
    faces += [np.column_stack((np.full(sides, top), (j + 1) % sides, j)),
              np.column_stack((np.full(sides, bottom), last + j, last + (j + 1) % sides))]
    return vertices, np.concatenate(faces)[:, ::-1].astype(np.int32)     # outward


def inertia_ellipsoid(mass, com, rotational_inertia):
    """(semi-axes (3,) m, principal axes (3, 3), centre (3,) m) of the uniform solid ellipsoid
    of ``mass`` (kg) and ``rotational_inertia`` (3, 3) kg m^2 about ``com`` (3,) m:
    ``a_k^2 = 5 (I_1 + I_2 + I_3 - 2 I_k) / (2 m)``, the thinnest axis at least 2 % of the
    longest (a flat plate stays visible)."""
    moments, axes = np.linalg.eigh(rotational_inertia)
    squares = np.maximum(5.0 * (moments.sum() - 2.0 * moments) / (2.0 * mass), 0.0)
    semi = np.sqrt(squares)
    return np.maximum(semi, 0.02 * semi.max()), axes, np.asarray(com, dtype=float)


def _ellipsoid(model, j, poses):
    semi, axes, centre = inertia_ellipsoid(model.body_mass[j], model.body_com[j],
                                           model.body_rotational_inertia[j])
    vertices, faces = ellipsoid_mesh(semi, axes, centre)
    return Solid(model.body_names[j], vertices, faces, poses[:, j].copy(), COLORS["body"],
                 model.body_names[j])


def _with_flow(scene, loads):
    """``scene`` with the vortices or the velocity arrows of the loads' first flow."""
    from softloco.loads.flows import KarmanVortexStreet

    flows = [load.flow for load in loads if getattr(load, "flow", None) is not None]
    if not flows:
        return scene
    flow, height = flows[0], scene.base[:, 2, 3]
    if isinstance(flow, KarmanVortexStreet):
        street = [flow.vortices(t) for t in scene.time]
        positions = np.stack([np.column_stack((xy, np.full(len(xy), z)))
                              for (xy, _), z in zip(street, height, strict=True)])
        colors = np.array([COLORS["ccw"] if g > 0 else COLORS["cw"] for g in street[0][1]])
        return replace(scene, vortices=Markers(positions, colors, flow.core_radius))
    return replace(scene, arrows=_arrows(scene, flow))


def _arrows(scene, flow, count=7):
    """Velocity arrows on a count x count grid in the world (x, y) plane centred on the base
    at each frame, spanning twice the model's size; the fastest is 0.6 grid step long. None
    for still water or air (no velocity at any frame)."""
    size = scene.size()
    offsets = np.linspace(-size, size, count)
    grid = np.stack(np.meshgrid(offsets, offsets, [0.0], indexing="ij"), axis=-1).reshape(-1, 3)
    starts = scene.base[:, None, :3, 3] + grid[None]
    velocity = np.stack([flow.velocity(points, t) for points, t in
                         zip(starts, scene.time, strict=True)])
    fastest = float(np.linalg.norm(velocity, axis=-1).max())
    if fastest == 0.0:
        return None
    return Arrows(starts, starts + 0.6 * (offsets[1] - offsets[0]) / fastest * velocity)
