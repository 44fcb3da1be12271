"""The one function that sums the loads' outputs for the dynamics (the loads interface is
documented in :mod:`softloco.loads.interface`); here, below the loads, so that the statics and
the integrators share it without the dynamics importing the loads."""

import numpy as np

from softloco.errors import StateError, field_error


def _checked(array, shape, field, load):
    array = np.asarray(array, dtype=float)
    if array.shape != shape:
        raise field_error(StateError, f"{field} of load {type(load).__name__}", array.shape,
                          f"must have shape {shape}")
    return array


def sum_loads(loads, t, model, poses, body_twists, q, dq):
    """Sum of the loads' outputs: external wrench (nb, 6) or None, added inertia (nb, 6, 6) or
    None, generalized force (nv,) (zeros without any), added modal inertia (nb, NE, 6 + NE) or
    None."""
    nb = model.nb
    NE = model.modal_point_shapes.shape[3]
    wrench, added, force, modal = None, None, np.zeros(model.nv), None
    for load in loads:
        out = load.wrenches(t, model, poses, body_twists, q, dq)
        if not isinstance(out, tuple | list) or len(out) not in (2, 3, 4):
            raise field_error(StateError, f"wrenches() of load {type(load).__name__}", out,
                              "must return a tuple of 2 to 4 items (arrays or None)")
        w, a = out[0], out[1]
        if w is not None:
            w = _checked(w, (nb, 6), "external_wrench", load)
            wrench = w if wrench is None else wrench + w
        if a is not None:
            a = _checked(a, (nb, 6, 6), "added_inertia", load)
            added = a if added is None else added + a
        if len(out) >= 3 and out[2] is not None:
            force += _checked(out[2], (model.nv,), "generalized_force", load)
        if len(out) == 4 and out[3] is not None:
            m = _checked(out[3], (nb, NE, 6 + NE), "added_modal_inertia", load)
            modal = m if modal is None else modal + m
    return wrench, added, force, modal
