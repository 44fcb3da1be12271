"""The shapes drawn for the two applications and for a URDF robot, against their closed forms:
the MAV's thorax is the paper's ellipsoid and its wings' trailing edges the elliptic chord aft
of the leading edge; the dead fish's vortices sit where eq. 38 puts them; a URDF's visuals sit
on their links where the file's origins put them."""

import math

import numpy as np
import pytest

from softloco.io.modelfile import load_model_file, loads_model_file
from softloco.io.results import load_result
from softloco.scenarios import dead_fish_kvs
from softloco.scenarios.files import shipped_files
from softloco.viz.scene import inertia_ellipsoid, run_scene
from softloco.viz.viewer import Viewer, load_scenes
from tests.viewer.conftest import in_a_stream
from tests.viewer.meshes import volume


@pytest.fixture(scope="module")
def mav_scene(tmp_path_factory):
    path = tmp_path_factory.mktemp("mav") / "mav.h5"
    load_model_file(shipped_files()["mav-hovering"]).simulate(output=path, duration=0.004,
                                                              samples=3)
    return run_scene(load_result(path), "mav")


def test_the_mav_thorax_is_the_papers_ellipsoid(mav_scene):
    body, = [solid for solid in mav_scene.solids if solid.body == "body"]
    local = body.vertices
    semi = np.sort(np.ptp(local, axis=0) / 2)
    # half-axes a = 8.5 mm (twice) and b = 28 mm (Section 7); the mesh's poles and equator
    np.testing.assert_allclose(semi, [8.5e-3, 8.5e-3, 28e-3], rtol=1e-3)
    moments = np.sort(np.linalg.eigvalsh(np.diag([1.47275e-07, 1.47275e-07, 2.4854e-08])))
    np.testing.assert_allclose(np.sort(inertia_ellipsoid(0.86e-3, np.zeros(3), np.diag(
        moments))[0]), [8.5e-3, 8.5e-3, 28e-3], rtol=1e-6)


@pytest.mark.parametrize("wing", ["right_wing", "left_wing"])
def test_the_mav_wings_carry_the_elliptic_chord(mav_scene, wing):
    surface, = [mesh for mesh in mav_scene.deforming if mesh.name == f"{wing} (wing)"]
    n = surface.vertices.shape[1] // 2
    for vertices in surface.vertices:
        leading, trailing = vertices[:n], vertices[n:]
        X = np.linalg.norm(leading - leading[0], axis=1)      # the edge only twists: straight
        np.testing.assert_allclose(X[-1], 0.07, rtol=1e-12)
        chord = np.linalg.norm(trailing - leading, axis=1)
        np.testing.assert_allclose(chord, 31.5e-3 * np.sqrt(np.clip(1 - (X / 0.07) ** 2, 0, 1)),
                                   rtol=1e-9, atol=1e-12)
        span = (leading[-1] - leading[0]) / X[-1]
        np.testing.assert_allclose((trailing - leading) @ span, 0.0, atol=1e-12)


def test_the_fish_vortices_are_those_of_eq_38(tmp_path):
    path = tmp_path / "fish.h5"
    dead_fish_kvs.run(duration=0.02, segments=4, gauss_points=2, output=path)
    scene, = load_scenes(path)
    v_inf, gamma, L, D, count, phase = 0.57, 0.05, 0.208, 0.07, 64, 0.0
    v_c = v_inf - gamma / (2 * L) * math.tanh(math.pi * D / L)
    i = np.arange(count)
    for k, t in enumerate(scene.time):
        x = phase + (i - (count - 1) / 2) * L / 2 + v_c * t
        y = np.where(i % 2 == 0, D / 2, -D / 2)
        np.testing.assert_allclose(scene.vortices.positions[k, :, 0], x, atol=1e-14)
        np.testing.assert_allclose(scene.vortices.positions[k, :, 1], y, atol=1e-15)
    # Gamma_i = -(-1)^i Gamma: even vortices turn clockwise (blue), odd counter-clockwise (red)
    assert scene.vortices.colors[0, 2] > scene.vortices.colors[0, 0]
    assert scene.vortices.colors[1, 0] > scene.vortices.colors[1, 2]
    np.testing.assert_allclose(scene.vortices.radius, 0.015)


URDF = """<?xml version="1.0"?>
<robot name="tool">
  <link name="base">
    <inertial><mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0.1 0 0" rpy="0 0 1.5707963267948966"/>
      <geometry><box size="0.2 0.1 0.05"/></geometry></visual>
  </link>
  <link name="cap">
    <inertial><mass value="0.1"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
    <visual><origin xyz="0 0 0.02"/>
      <geometry><cylinder radius="0.01" length="0.04"/></geometry></visual>
  </link>
  <link name="arm">
    <inertial><mass value="0.2"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
    <visual><geometry><mesh filename="cube.stl" scale="0.1 0.1 0.1"/></geometry></visual>
    <visual><geometry><mesh filename="cube_ascii.stl" scale="0.2 0.2 0.2"/></geometry></visual>
    <visual><geometry><mesh filename="package://elsewhere/part.dae"/></geometry></visual>
  </link>
  <link name="bare">
    <inertial><mass value="0.2"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
  </link>
  <joint name="weld" type="fixed">
    <parent link="base"/><child link="cap"/><origin xyz="0 0 0.3"/></joint>
  <joint name="hinge" type="revolute">
    <parent link="base"/><child link="arm"/><origin xyz="0.2 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="hinge2" type="revolute">
    <parent link="arm"/><child link="bare"/><origin xyz="0.2 0 0"/><axis xyz="0 0 1"/></joint>
</robot>
"""

MODEL = """format = "softloco-model 1"
[model]
gravity = [0.0, 0.0, 0.0]
urdf = "tool.urdf"
[initial_state]
twist = [0.1, 0.0, 0.0, 0.0, 0.0, 2.0]
[simulation]
duration = 0.05
samples = 3
method = "dopri5"
"""


def _unit_cube():
    """The 12 triangles (12, 3, 3) of the unit cube [0, 1]^3, turning outward."""
    from softloco.viz.urdf_visuals import box_mesh

    vertices, faces = box_mesh(np.full(3, 0.5))
    return (vertices + 0.5)[faces]


def _write_stl(triangles, binary, path):
    if binary:
        record = np.zeros(len(triangles), dtype=[("normal", "<f4", 3), ("corners", "<f4", (3, 3)),
                                                 ("attribute", "<u2")])
        record["corners"] = triangles
        path.write_bytes(b"\0" * 80 + len(triangles).to_bytes(4, "little") + record.tobytes())
        return
    facets = "".join("facet normal 0 0 0\nouter loop\n" + "".join(
        f"vertex {x} {y} {z}\n" for x, y, z in t) + "endloop\nendfacet\n" for t in triangles)
    path.write_text(f"solid cube\n{facets}endsolid cube\n")


def test_urdf_visuals_sit_on_their_links(tmp_path):
    (tmp_path / "tool.urdf").write_text(URDF)
    _write_stl(_unit_cube(), True, tmp_path / "cube.stl")
    _write_stl(_unit_cube(), False, tmp_path / "cube_ascii.stl")
    (tmp_path / "tool.toml").write_text(MODEL)
    spec = loads_model_file(MODEL, str(tmp_path / "tool.toml"), tmp_path)
    trajectory = spec.simulate(output=tmp_path / "tool.h5")
    scene = run_scene(load_result(tmp_path / "tool.h5"), "tool")
    solids = {solid.name: solid for solid in scene.solids}
    # the arm's STL meshes (a package:// one left out), the bare link's inertia ellipsoid
    assert set(solids) == {"base.visual[0]", "cap.visual[0]", "arm.visual[0]", "arm.visual[1]",
                           "bare"}
    for name, side in (("arm.visual[0]", 0.1), ("arm.visual[1]", 0.2)):
        np.testing.assert_allclose(volume(solids[name].vertices, solids[name].faces), side ** 3,
                                   rtol=1e-6)       # float32 corners
        assert solids[name].body == "arm"
    box, cap = solids["base.visual[0]"], solids["cap.visual[0]"]
    assert box.body == cap.body == "base"
    # the box turned by 90 deg about z: 0.1 along x, 0.2 along y, centred 0.1 m ahead
    np.testing.assert_allclose(np.ptp(box.vertices, axis=0), [0.1, 0.2, 0.05], atol=1e-15)
    np.testing.assert_allclose(box.vertices.mean(axis=0), [0.1, 0.0, 0.0], atol=1e-15)
    # the cap's cylinder: 0.3 m up (the weld), 0.02 more (its origin), 0.04 long along z
    np.testing.assert_allclose(cap.vertices[:, 2].min(), 0.3, atol=1e-15)
    np.testing.assert_allclose(cap.vertices[:, 2].max(), 0.34, atol=1e-15)
    np.testing.assert_allclose(box.poses, trajectory.base_pose, atol=1e-15)
    with Viewer([scene], port=0) as viewer:
        positions = viewer.body_positions(trajectory.time[-1])
    np.testing.assert_allclose(positions["run0/base.visual[0]"],
                               trajectory.base_pose[-1, :3, 3], atol=1e-15)


RIGID = """format = "softloco-model 1"
[model]
gravity = [0.0, 0.0, 0.0]
[bodies.hull]
mass = 0.05
inertia = [1e-6, 4e-5, 4e-5]
[bodies.hull.points]
kind = "ElongatedBody"
length = 0.12
section = { kind = "EllipticSection", half_width = 0.01, half_height = 0.02 }
frame = { translation = [-0.06, 0.0, 0.0] }
[bodies.fin]
parent = "hull"
joint = { kind = "RevoluteJoint", axis = [1.0, 0.0, 0.0] }
placement = { translation = [0.0, 0.02, 0.0], rpy = [0.0, 0.0, 1.5707963267948966] }
mass = 1e-3
inertia = [1e-8, 1e-8, 1e-8]
points = { kind = "LiftingSurface", span = 0.05, chord = 0.03 }
""" + in_a_stream("hull", 0.2) + """
[[loads]]
kind = "QuasiSteadyAerodynamics"
wing = "fin"
chord_direction = [0.0, 0.0, -1.0]
[motions]
fin = { kind = "Harmonic", amplitude = 0.5, frequency = 10.0 }
[simulation]
duration = 0.05
samples = 4
method = "dopri5"
"""


def test_rigid_lines_and_lifting_surfaces(tmp_path):
    """A rigid ElongatedBody with a section is a tube along its line, a rigid LiftingSurface
    named by an aerodynamic load a plate of its chord, both moving with their bodies."""
    spec = loads_model_file(RIGID, str(tmp_path / "rigid.toml"), tmp_path)
    spec.simulate(output=tmp_path / "rigid.h5")
    trajectory = load_result(tmp_path / "rigid.h5")
    scene = run_scene(trajectory, "rigid")
    meshes = {mesh.name: mesh for mesh in scene.deforming}
    assert set(meshes) == {"hull", "fin (wing)"}
    assert {solid.name for solid in scene.solids} == {"fin"}   # the fin's inertia ellipsoid
    model = trajectory.model
    assert np.ptp(trajectory.q) > 0.1                    # the fin strokes
    for k, (pose, q) in enumerate(zip(scene.base, trajectory.q, strict=True)):
        # the hull's tube: from x = -0.06 to 0.06 in the hull's frame, half-sizes 0.01 and 0.02
        local = (meshes["hull"].vertices[k] - pose[:3, 3]) @ pose[:3, :3]
        np.testing.assert_allclose(local.min(axis=0), [-0.06, -0.01, -0.02], atol=1e-12)
        np.testing.assert_allclose(local.max(axis=0), [0.06, 0.01, 0.02], atol=1e-12)
        # the fin: its frame yawed by 90 deg (span x_fin = y_hull, y_fin = -x_hull), then
        # turned by q about the span; the leading edge along y_hull from (0, 0.02, 0) and the
        # chord 0.03 along R_x(q) (0, 0, -1) = (0, sin q, -cos q) in the fin's axes
        vertices = (meshes["fin (wing)"].vertices[k] - pose[:3, 3]) @ pose[:3, :3]
        n = vertices.shape[0] // 2
        leading, trailing = vertices[:n], vertices[n:]
        np.testing.assert_allclose(leading[:, 0], 0.0, atol=1e-12)
        np.testing.assert_allclose(leading[:, 2], 0.0, atol=1e-12)
        np.testing.assert_allclose(leading[[0, -1], 1], [0.02, 0.07], atol=1e-12)
        angle = q[model.joint_slice("fin")][0]
        np.testing.assert_allclose(trailing - leading, np.tile(
            0.03 * np.array([-np.sin(angle), 0.0, -np.cos(angle)]), (n, 1)), atol=1e-12)


def test_a_uniform_stream_is_drawn_as_equal_arrows_still_water_as_none(short_result, tmp_path):
    scene, = load_scenes(short_result)
    step = 2 * scene.size() / 6                 # a 7 x 7 grid spanning twice the model's size
    np.testing.assert_allclose(scene.arrows.ends - scene.arrows.starts,
                               np.broadcast_to([-0.6 * step, 0.0, 0.0], scene.arrows.ends.shape),
                               atol=1e-15)
    np.testing.assert_allclose(scene.arrows.starts.mean(axis=1), scene.base[:, :3, 3], atol=1e-15)
    from softloco.scenarios import eel_swimming

    eel_swimming.run(duration=0.01, segments=4, gauss_points=2, output=tmp_path / "eel.h5")
    eel, = load_scenes(tmp_path / "eel.h5")
    assert eel.arrows is None and eel.vortices is None and [m.name for m in eel.deforming] == [
        eel_swimming.BEAM]
