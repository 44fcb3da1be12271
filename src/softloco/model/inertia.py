"""Rigid-body inertia: mass, centre of mass and rotational inertia as a 6x6 spatial matrix."""

from dataclasses import dataclass

import numpy as np

from softloco.errors import ModelError, field_error
from softloco.spatial.lie import hat3
from softloco.validation import as_float_array, as_number

#: relative tolerance of the triangle inequality on the principal moments (round-off of thin
#: plates, whose moments satisfy it with equality)
TRIANGLE_TOLERANCE = 1e-6


@dataclass(frozen=True)
class RigidInertia:
    """Inertia of a rigid body, in its body frame.

    Attributes
    ----------
    mass : float
        Mass in kg, > 0.
    com : (3,) array
        Centre of mass in the body frame, m.
    rotational_inertia : (3, 3) array
        Inertia tensor about the centre of mass, in body axes, kg m^2; symmetric positive definite,
        its principal moments satisfying the triangle inequality I_1 + I_2 >= I_3.
    """

    mass: float
    com: np.ndarray = (0.0, 0.0, 0.0)
    rotational_inertia: np.ndarray = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))

    def __post_init__(self):
        mass = as_number(self.mass, "mass", ModelError, minimum=0.0)
        com = as_float_array(self.com, (3,), "com", ModelError)
        inertia = as_float_array(self.rotational_inertia, (3, 3), "rotational_inertia", ModelError)
        if not np.allclose(inertia, inertia.T, rtol=1e-9, atol=1e-12 * max(1.0, abs(inertia).max())):
            raise field_error(ModelError, "rotational_inertia", inertia.tolist(), "must be symmetric")
        inertia = 0.5 * (inertia + inertia.T)
        eigenvalues = np.linalg.eigvalsh(inertia)
        scale = max(eigenvalues.max(), 0.0)
        if eigenvalues.min() <= 1e-12 * scale or scale == 0.0:
            raise field_error(
                ModelError, "rotational_inertia", inertia.tolist(),
                f"must be positive definite (eigenvalues {eigenvalues.tolist()})",
            )
        # principal moments of a real mass distribution: I_1 + I_2 >= I_3 (equality: a plate)
        if eigenvalues[0] + eigenvalues[1] < eigenvalues[2] * (1.0 - TRIANGLE_TOLERANCE):
            raise field_error(
                ModelError, "rotational_inertia", inertia.tolist(),
                f"principal moments {eigenvalues.tolist()} violate the triangle inequality "
                f"I_1 + I_2 >= I_3 (no mass distribution has them)",
            )
        object.__setattr__(self, "mass", mass)
        object.__setattr__(self, "com", com)
        object.__setattr__(self, "rotational_inertia", inertia)

    def matrix(self):
        """Return the (6, 6) spatial inertia about the body-frame origin, ``[linear; angular]``.

        ``M = [[m I, -m c^], [m c^, J_c - m c^ c^]]`` so that ``M @ eta`` is the momentum wrench.
        """
        return spatial_inertia_matrix(self.mass, self.com, self.rotational_inertia)

    @classmethod
    def from_matrix(cls, matrix):
        """Recover mass, centre of mass and rotational inertia from a (6, 6) spatial inertia."""
        matrix = np.asarray(matrix, dtype=float)
        mass = matrix[0, 0]
        mc_hat = matrix[3:, :3]
        com = np.array([mc_hat[2, 1], mc_hat[0, 2], mc_hat[1, 0]]) / mass
        c_hat = hat3(com)
        return cls(mass, com, matrix[3:, 3:] + mass * c_hat @ c_hat)

    def combined(self, other, placement):
        """Inertia of this body rigidly joined to ``other`` whose frame sits at ``placement`` (4x4)."""
        rotation, position = placement[:3, :3], placement[:3, 3]
        return RigidInertia.from_matrix(
            self.matrix()
            + spatial_inertia_matrix(
                other.mass,
                rotation @ other.com + position,
                rotation @ other.rotational_inertia @ rotation.T,
            )
        )


def spatial_inertia_matrix(mass, com, rotational_inertia):
    """(6, 6) spatial inertia about the frame origin from mass (kg), com (3,) m, J_c (3, 3) kg m^2."""
    c_hat = hat3(np.asarray(com, dtype=float))
    matrix = np.zeros((6, 6))
    matrix[:3, :3] = mass * np.eye(3)
    matrix[:3, 3:] = -mass * c_hat
    matrix[3:, :3] = mass * c_hat
    matrix[3:, 3:] = np.asarray(rotational_inertia, dtype=float) - mass * c_hat @ c_hat
    return matrix
