"""Closed-form measures of triangle meshes for the viewer tests."""

import numpy as np


def volume(vertices, faces):
    """Signed volume enclosed by a closed triangle mesh (divergence theorem): positive when
    the faces turn outward (counter-clockwise seen from outside)."""
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    return np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0
