"""The loads interface; :func:`softloco.dynamics.external.sum_loads` sums the loads' outputs.

A load is any object with

``wrenches(t, model, poses, body_twists, q, dq)``
    ``t`` (s); ``poses`` (nb, 4, 4) body to world; ``body_twists`` (nb, 6) body frames
    ``[m/s; rad/s]``; ``q``, ``dq`` (nv,) joint and modal coordinates and velocities (imposed
    ones from their laws). All inputs are read-only. Returns ``(external_wrench,
    added_inertia)``, ``(external_wrench, added_inertia, generalized_force)`` or
    ``(external_wrench, added_inertia, generalized_force, added_modal_inertia)``:

    * ``external_wrench`` (nb, 6) or None: ``[f (N); m (N m)]`` on each body, body frame, about
      the body origin;
    * ``added_inertia`` (nb, 6, 6) or None: body frame, the load ``-A_j d(eta_j)/dt`` (added
      mass), which enters the articulated inertias exactly;
    * ``generalized_force`` (nv,) or None: forces on the coordinates; at the modal coordinates
      of a floating-frame body, the projection ``J^T F`` of loads on its sections.
    * ``added_modal_inertia`` (nb, NE, 6 + NE) or None: the modal blocks of an added inertia
      on floating-frame bodies (see :func:`softloco.mixed_dynamics`).

``report(t, model, poses, body_twists, q, dq)`` (optional)
    ``{name: array}`` recorded at every sample in ``Trajectory.load_reports``.

The loads of :mod:`softloco.loads` are compiled point loads
(:class:`softloco.loads.points.PointLoad`): ``simulate`` evaluates them inside its compiled
step loop and calls none of these methods there; any other object with this interface is a
Python load, called once per evaluation (the slow path, about 40 us per call more).
"""

from softloco.dynamics.external import sum_loads

__all__ = ["sum_loads"]
