"""Plots and animations (Matplotlib). Never imported by the numerical core."""
