"""External loads acting on bodies and beams.

A load is an object with ``wrenches(t, model, poses, body_twists) -> (external_wrench,
added_inertia)``: ``external_wrench`` (nb, 6) body frames about the body origins, or None;
``added_inertia`` (nb, 6, 6) body frames (the load ``-A eta_dot``), or None. Gravity belongs to
the model (``ModelBuilder(gravity=...)``) and is not a load object.
"""

from softloco.loads.beam_loads import DistributedLoad, TipLoad

__all__ = ["DistributedLoad", "TipLoad"]
