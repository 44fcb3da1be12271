"""The ``<visual>`` geometry of a URDF robot, as meshes on the bodies of a stored run.

A run of a model file with ``[model] urdf = "robot.urdf"`` (``softloco run robot.toml``)
keeps the file's text in its result file; the URDF is read again from there (its path
relative to the model file's folder) when the run is drawn. Each link's visuals are placed by
their ``<origin xyz rpy>`` (the URDF loader's conventions, :mod:`softloco.io.urdf`) in the link
frame, which is a body of the model or, for a link merged by a fixed joint, one of its named
frames. Geometries: ``box size``, ``cylinder radius length`` (along z), ``sphere radius`` and
``mesh filename scale`` for STL files (binary or ASCII; a path relative to the URDF's folder).
Other meshes (``package://`` paths, COLLADA, OBJ) are left out: the body is then drawn as its
inertia ellipsoid (:mod:`.scene`).
"""

import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from softloco.io.urdf import rpy_to_matrix


def urdf_solids(trajectory, poses):
    """The :class:`~softloco.viz.scene.Solid` of every URDF visual of the run's model file,
    moving with the body poses (nk, nb, 4, 4); [] when the run has no URDF or it cannot be
    read any more."""
    path = _urdf_path(trajectory.metadata.get("model_file"))
    if path is None:
        return []
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError):
        return []
    model, solids = trajectory.model, []
    for link in root.iter("link"):
        frame = _link_frame(model, link.get("name"))
        if frame is None:
            continue
        j, placement = frame
        for k, visual in enumerate(link.iter("visual")):
            mesh = _visual_mesh(visual, path.parent)
            if mesh is not None:
                vertices = (placement[:3, :3] @ mesh[0].T).T + placement[:3, 3]
                solids.append(_solid(f"{link.get('name')}.visual[{k}]", model.body_names[j],
                                     vertices, mesh[1], poses[:, j]))
    return solids


def _solid(name, body, vertices, faces, poses):
    from softloco.viz.scene import COLORS, Solid

    return Solid(name, vertices, faces, poses.copy(), COLORS["body"], body)


def _urdf_path(model_file):
    """The URDF file named by a model file's ``[model] urdf``, or None."""
    if not isinstance(model_file, dict) or not isinstance(model_file.get("text"), str):
        return None
    try:
        urdf = tomllib.loads(model_file["text"]).get("model", {}).get("urdf")
    except tomllib.TOMLDecodeError:
        return None
    if not isinstance(urdf, str):
        return None
    path = Path(str(model_file.get("source", "."))).parent / urdf
    return path if path.is_file() else None


def _link_frame(model, name):
    """(body index, placement (4, 4) in its frame) of the link ``name``, or None."""
    if name in model.body_names:
        return model.body_names.index(name), np.eye(4)
    return model.frames.get(name)


def _floats(element, attribute, default):
    text = element.get(attribute) if element is not None else None
    try:
        return np.array([float(v) for v in text.split()]) if text else np.array(default, float)
    except ValueError:
        return np.array(default, dtype=float)


def _visual_mesh(visual, folder):
    """(vertices (n, 3), faces) of a ``<visual>`` in its link frame, or None."""
    from softloco.viz.scene import ellipsoid_mesh

    origin = visual.find("origin")
    rotation = rpy_to_matrix(_floats(origin, "rpy", (0.0, 0.0, 0.0)))
    offset = _floats(origin, "xyz", (0.0, 0.0, 0.0))
    geometry = visual.find("geometry")
    shape = None if geometry is None or len(geometry) == 0 else geometry[0]
    if shape is None:
        return None
    if shape.tag == "box":
        vertices, faces = box_mesh(_floats(shape, "size", (0.0, 0.0, 0.0)) / 2)
    elif shape.tag == "sphere":
        vertices, faces = ellipsoid_mesh(np.full(3, float(_floats(shape, "radius", (0.0,))[0])))
    elif shape.tag == "cylinder":
        radius = float(_floats(shape, "radius", (0.0,))[0])
        vertices, faces = cylinder_mesh(radius, float(_floats(shape, "length", (0.0,))[0]))
    elif shape.tag == "mesh":
        mesh = _stl(folder / shape.get("filename", "")) if shape.get("filename", "").lower(
        ).endswith(".stl") and "://" not in shape.get("filename", "") else None
        if mesh is None:
            return None
        vertices, faces = mesh[0] * _floats(shape, "scale", (1.0, 1.0, 1.0)), mesh[1]
    else:
        return None
    return (rotation @ vertices.T).T + offset, faces


def box_mesh(half):
    """Vertices (8, 3) and faces (12, 3) of the box of half-sizes ``half`` (3,) m."""
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    faces = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                      [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    return corners * half, faces.astype(np.int32)


def cylinder_mesh(radius, length, sides=16):
    """Vertices and faces of the closed cylinder of ``radius`` and ``length`` (m) along z."""
    from softloco.viz.scene import tube_mesh

    frames = np.tile(np.eye(4), (1, 2, 1, 1))
    frames[0, :, :3, :3] = [[0, 1, 0], [0, 0, 1], [1, 0, 0]]   # s along z, n along x
    frames[0, :, 2, 3] = (-length / 2, length / 2)
    vertices, faces = tube_mesh(frames, np.full(2, radius), np.full(2, radius), sides)
    return vertices[0], faces


def _stl(path):
    """(vertices (3 nf, 3), faces (nf, 3)) of a binary or ASCII STL file, or None."""
    try:
        data = path.read_bytes()
    except OSError:
        return None
    if len(data) >= 84 and len(data) == 84 + 50 * int.from_bytes(data[80:84], "little"):
        records = np.frombuffer(data, dtype=np.dtype([("normal", "<f4", 3),
                                                      ("corners", "<f4", (3, 3)),
                                                      ("attribute", "<u2")]), offset=84)
        vertices = records["corners"].reshape(-1, 3).astype(float)
    else:
        words = data.decode("ascii", errors="replace").split()
        try:
            vertices = np.array([[float(v) for v in words[k + 1:k + 4]] for k, word in
                                 enumerate(words) if word == "vertex"]).reshape(-1, 3)
        except ValueError:
            return None
    if vertices.size == 0 or vertices.shape[0] % 3:
        return None
    return vertices, np.arange(vertices.shape[0], dtype=np.int32).reshape(-1, 3)
