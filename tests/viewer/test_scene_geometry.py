"""The meshes the viewer and the animations draw, against closed forms: the inertia ellipsoid
of a solid ellipsoid is that ellipsoid; a straight tube's closed mesh encloses the volume of
its polygonal prism; the ellipsoid mesh lies on the ellipsoid; a box's mesh, its volume."""

import numpy as np

from softloco.viz.scene import ellipsoid_mesh, inertia_ellipsoid, tube_mesh
from softloco.viz.urdf_visuals import box_mesh, cylinder_mesh
from tests.viewer.meshes import volume


def _rotation(seed):
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))


def test_inertia_ellipsoid_of_a_solid_ellipsoid_is_itself():
    mass, semi, axes, com = 0.3, np.array([0.05, 0.02, 0.01]), _rotation(1), np.array([1, 2, 3.0])
    moments = mass / 5 * np.array([semi[1] ** 2 + semi[2] ** 2, semi[0] ** 2 + semi[2] ** 2,
                                   semi[0] ** 2 + semi[1] ** 2])
    found, principal, centre = inertia_ellipsoid(mass, com, axes @ np.diag(moments) @ axes.T)
    order = np.argsort(found)[::-1]
    np.testing.assert_allclose(found[order], semi, rtol=1e-12)
    for k in range(3):      # the same axes, up to sign
        np.testing.assert_allclose(abs(principal[:, order[k]] @ axes[:, k]), 1.0, rtol=1e-12)
    np.testing.assert_array_equal(centre, com)


def test_a_flat_plate_keeps_a_visible_thickness():
    semi, _, _ = inertia_ellipsoid(1.0, np.zeros(3), np.diag([1.0, 2.0, 3.0]) * 1e-3)
    assert semi.min() >= 0.02 * semi.max() > 0


def test_ellipsoid_mesh_lies_on_the_ellipsoid_and_is_closed():
    semi, rotation, centre = np.array([0.3, 0.2, 0.1]), _rotation(2), np.array([0.5, 0, -1.0])
    vertices, faces = ellipsoid_mesh(semi, rotation, centre, rings=40, sides=64)
    local = (vertices - centre) @ rotation / semi
    np.testing.assert_allclose(np.linalg.norm(local, axis=1), 1.0, rtol=1e-12)
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert np.all(counts == 2)          # every edge shared by two triangles: closed
    np.testing.assert_allclose(volume(vertices, faces), 4 / 3 * np.pi * semi.prod(), rtol=5e-3)


def test_a_straight_tube_encloses_its_prism():
    length, a, b, sides = 0.4, 0.03, 0.01, 16
    frames = np.tile(_pose(_rotation(3), [0.1, -0.2, 0.3]), (2, 5, 1, 1))
    frames[..., :3, 3] += np.linspace(0, length, 5)[:, None] * frames[0, 0, :3, 0]
    vertices, faces = tube_mesh(frames, np.full(5, a), np.full(5, b), sides)
    assert vertices.shape == (2, 5 * sides + 2, 3)
    prism = length * sides / 2 * np.sin(2 * np.pi / sides) * a * b
    np.testing.assert_allclose(volume(vertices[1], faces), prism, rtol=1e-12)
    local = (vertices[0, :-2] - frames[0, 0, :3, 3]) @ frames[0, 0, :3, :3]
    np.testing.assert_allclose((local[:, 1] / a) ** 2 + (local[:, 2] / b) ** 2, 1.0, rtol=1e-12)


def test_box_and_cylinder_volumes():
    vertices, faces = box_mesh(np.array([0.1, 0.2, 0.05]))
    np.testing.assert_allclose(volume(vertices, faces), 0.2 * 0.4 * 0.1, rtol=1e-12)
    vertices, faces = cylinder_mesh(0.05, 0.3, sides=32)
    np.testing.assert_allclose(vertices[:, 2].min(), -0.15)
    np.testing.assert_allclose(volume(vertices, faces),
                               0.3 * 16 * np.sin(2 * np.pi / 32) * 0.05 ** 2, rtol=1e-12)


def _pose(rotation, position):
    g = np.eye(4)
    g[:3, :3], g[:3, 3] = rotation, position
    return g
