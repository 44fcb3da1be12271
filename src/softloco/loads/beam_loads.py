"""Dead and follower wrenches on material points: tip wrenches and distributed wrench densities.

Both are point loads (:mod:`softloco.loads.points`) of the kind ``LOAD_WRENCH``: a wrench
density fixed in the world (a dead load, ``frame='world'``) or in the point's section frame (a
follower load, ``frame='local'``), applied at the quadrature points of a body's or beam's
material points (:class:`DistributedLoad`) or at the end section of its line
(:class:`TipLoad`). They act on rigid bodies, geometrically exact beams and floating-frame
beams alike (on the modes too).
"""

import numpy as np

from softloco.errors import ModelError, field_error
from softloco.loads.points import (
    COEF_COLUMNS,
    LOAD_WRENCH,
    SCALAR_COLUMNS,
    LoadRows,
    PointLoad,
    point_set_of,
)
from softloco.validation import as_float_array


def _check_frame(frame):
    if frame not in ("world", "local"):
        raise field_error(ModelError, "frame", frame, "must be 'world' or 'local'")
    return frame


def _rows(model, name, frame, density, tip):
    """LoadRows of a wrench ``density`` (n, 6) at the quadrature points, or of the wrench
    ``tip`` (6,) at the end point, of the material points ``name``."""
    points = point_set_of(model, name, "beam")
    if tip is not None and points.end < 0:
        raise field_error(ModelError, "beam", name,
                          "its material points have no end section (a PointCloud)")
    rows = points.count + (points.end >= 0)
    coef = np.zeros((rows, COEF_COLUMNS))
    if tip is None:
        coef[:points.count, :6] = density
    else:
        coef[points.count, :6] = tip
    scalars = np.zeros(SCALAR_COLUMNS)
    scalars[0] = float(frame == "world")
    return [LoadRows(LOAD_WRENCH, points, None, scalars, coef, np.zeros((rows, 6, 6)))]


class TipLoad(PointLoad):
    """A wrench ``[f (N); m (N m)]`` at the end section of a beam (or of a rigid body's line of
    sections), about the section's centre.

    ``frame='world'``: a dead load with fixed world components; ``frame='local'``: a follower
    load fixed in the tip cross-section frame.
    """

    def __init__(self, beam, wrench, frame="world"):
        self.beam = beam
        self.wrench = as_float_array(wrench, (6,), "wrench", ModelError)
        self.frame = _check_frame(frame)

    def rows(self, model):
        return _rows(model, self.beam, self.frame, None, self.wrench)


class DistributedLoad(PointLoad):
    """A wrench density along a beam (or a rigid body's line of sections), integrated over its
    material points.

    ``density(X) -> (n, 6)`` gives ``[force per length (N/m); couple per length (N)]`` at the
    abscissae ``X`` (n,), in world axes (``frame='world'``) or in the cross-section axes
    (``frame='local'``); a constant (6,) array is accepted too. It is evaluated once, at the
    points' abscissae.
    """

    def __init__(self, beam, density, frame="world"):
        self.beam = beam
        if callable(density):
            self.density = density
        else:
            constant = as_float_array(density, (6,), "density", ModelError)
            self.density = lambda X: np.broadcast_to(constant, (np.size(X), 6))
        self.frame = _check_frame(frame)

    def rows(self, model):
        X = model.point_set(self.beam, "beam").points.abscissa
        try:
            density = as_float_array(self.density(X.copy()), (X.size, 6), "density", ModelError)
        except TypeError as error:
            raise field_error(ModelError, "density", self.density,
                              f"must map abscissae (n,) to densities (n, 6): {error}") from None
        return _rows(model, self.beam, self.frame, density, None)
