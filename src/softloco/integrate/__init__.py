"""Time integration of a mobile multibody system (base pose on SE(3), joints in R^n)."""

from softloco.integrate.fixed_step import rk4_step, simulate_fixed_step

__all__ = ["rk4_step", "simulate_fixed_step"]
