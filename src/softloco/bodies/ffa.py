"""Floating Frame Approach (the paper's Sections 5.1-5.2 and Appendix 2): a beam becomes one
body, a floating (cantilever) frame at its root plus elastic deformation on a modal basis.

The generalized Newton-Euler model (eq. 17) is integrated at run time by Gauss quadrature over
``inertia_points`` sections with the exact kinematics of :mod:`softloco.dynamics.modal`; the
modal stiffness and damping are constant:
``K = int B^T K_s B dX`` and ``D = int B^T C_s B dX`` with the linear strain of the modes
``B(X) = [Phi_d' + e1^ Phi_r; Phi_r']`` (6, ne) restricted to the beam's free strain components,
and the section stiffness K_s and viscous constants C_s of the beam.
"""

from dataclasses import dataclass

import numpy as np

from softloco.bodies.gea import gauss_legendre, segment_inertia
from softloco.bodies.modes import ModalBasis
from softloco.errors import ModelError, field_error
from softloco.model.builder import translation
from softloco.model.joints import FixedJoint
from softloco.model.points import PointSet

_E1_HAT = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


@dataclass(frozen=True)
class FloatingFrame:
    """Discretization choice: a modal body on ``basis``; ``load_points`` Gauss points carry the
    distributed loads (the paper uses 4), ``inertia_points`` integrate the inertia terms."""

    basis: ModalBasis
    load_points: int = 4
    inertia_points: int = 12

    def __post_init__(self):
        if not isinstance(self.basis, ModalBasis):
            raise field_error(ModelError, "basis", self.basis, "must be a softloco modal basis")
        for name in ("load_points", "inertia_points"):
            value = getattr(self, name)
            if not isinstance(value, int | np.integer) or value < 1:
                raise field_error(ModelError, name, value, "must be an integer >= 1")

    def add_to(self, builder, name, beam, parent, placement):
        """Add ``beam`` to ``builder`` as one modal body ``name`` clamped to ``parent`` at
        ``placement`` (its children hang at its tip section); returns None (no segments)."""
        if parent is None:
            raise field_error(ModelError, "parent", None,
                              f"a floating-frame beam ({name!r}) needs a rigid parent: the "
                              "reference body must be rigid")
        modal = compile_modal_body(beam, self)
        builder.add_body(name, parent, FixedJoint(), modal.rigid_inertia, placement=placement,
                         joint_name=f"{name}.root", modal=modal)
        X, weight = modal.load_scalars[:, 0], modal.load_scalars[:, 1]
        rest = np.tile(np.eye(4), (X.size, 1, 1))
        rest[:, 0, 3] = X
        builder.add_point_set(PointSet.line(
            name, "modal", name, rest, X, weight, translation((beam.length, 0.0, 0.0)),
            beam.length, shapes=modal.load_shapes, end_shapes=modal.tip_shapes,
            section=beam.section))


def section_inertia_density(beam, X):
    """Section inertia per unit length (n, 6, 6) in the section frames, kg/m and kg m."""
    p = beam.section.properties(X)
    rho = beam.density
    out = np.zeros((np.size(X), 6, 6))
    for axis in range(3):
        out[:, axis, axis] = rho * p.area
    out[:, 3, 3] = rho * p.polar
    out[:, 4, 4] = rho * p.I_n
    out[:, 5, 5] = rho * p.I_a
    return out


def modal_strain_matrix(Phi_d, Phi_r, dPhi_d, dPhi_r):
    """Linear strain of the modes B (n, 6, ne) = [Phi_d' + e1^ Phi_r; Phi_r']."""
    return np.concatenate((dPhi_d + np.einsum("ab,nbk->nak", _E1_HAT, Phi_r), dPhi_r), axis=1)


@dataclass(frozen=True)
class ModalBody:
    """Everything the compiled algorithm needs of one modal body.

    scalars (n, 2): abscissa and weight of the inertia points; inertia (n, 6, 6); shapes
    (n, 2, 3, ne): Phi_d and Phi_r; tip_shapes (2, 3, ne) at X = l; length (m); stiffness and
    damping (ne, ne); names of the modes; rigid_inertia: the body's inertia at rest;
    load_scalars (p, 2) and load_shapes (p, 2, 3, ne): abscissa, weight and shapes at the
    ``load_points`` Gauss points where distributed loads are sampled (see
    :func:`softloco.dynamics.modal.section_motion` for a section's pose, Jacobian and twist);
    basis: the :class:`~softloco.bodies.modes.ModalBasis` (shapes anywhere along the span).
    """

    scalars: np.ndarray
    inertia: np.ndarray
    shapes: np.ndarray
    tip_shapes: np.ndarray
    length: float
    stiffness: np.ndarray
    damping: np.ndarray
    names: tuple
    rigid_inertia: object
    load_scalars: np.ndarray
    load_shapes: np.ndarray
    basis: ModalBasis

    @property
    def count(self):
        return self.shapes.shape[-1]


def compile_modal_body(beam, discretization):
    """The :class:`ModalBody` of ``beam`` on ``discretization.basis``."""
    basis = discretization.basis.check(beam.length)
    X, w = gauss_legendre(0.0, beam.length, discretization.inertia_points)
    Phi_d, Phi_r, dPhi_d, dPhi_r = basis.evaluate(X)
    # only the free strain components store energy: the constrained ones (e.g. shear of a
    # Kirchhoff beam) are the modes' kinematic assumption, not springs of stiffness GA
    B = modal_strain_matrix(Phi_d, Phi_r, dPhi_d, dPhi_r)[:, beam.free_strains]
    K_s = beam.section_stiffness(X)[:, beam.free_strains]
    C_s = beam.section_damping(X)[:, beam.free_strains]
    stiffness = np.einsum("n,nak,na,nal->kl", w, B, K_s, B)
    damping = np.einsum("n,nak,na,nal->kl", w, B, C_s, B)
    diagonal = np.diag(stiffness)
    for k in np.flatnonzero(diagonal <= 1e-12 * max(diagonal.max(), 1e-300)):
        raise field_error(ModelError, "basis", basis.names[k],
                          "mode deforms only strain components the beam constrains "
                          f"(free strains {beam.free_strains.tolist()}): it would have no stiffness")
    tip_d, tip_r, _, _ = basis.evaluate(np.array([beam.length]))
    X_load, w_load = gauss_legendre(0.0, beam.length, discretization.load_points)
    load_d, load_r, _, _ = basis.evaluate(X_load)
    return ModalBody(
        scalars=np.column_stack((X, w)),
        inertia=section_inertia_density(beam, X),
        shapes=np.stack((Phi_d, Phi_r), axis=1),
        tip_shapes=np.stack((tip_d[0], tip_r[0])),
        length=beam.length,
        stiffness=0.5 * (stiffness + stiffness.T),
        damping=0.5 * (damping + damping.T),
        names=basis.names,
        rigid_inertia=segment_inertia(beam, 0.0, beam.length, discretization.inertia_points),
        load_scalars=np.column_stack((X_load, w_load)),
        load_shapes=np.stack((load_d, load_r), axis=1),
        basis=basis,
    )
