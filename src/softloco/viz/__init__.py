"""Plots, animations and the 3-D browser viewer (docs/viewer.md). Never imported by the
numerical core.

``softloco.viz.view(results, port=8080)`` and ``softloco.viz.export(results, path)`` are
:func:`softloco.viz.viewer.view` and :func:`softloco.viz.viewer.export`;
``softloco.viz.animate(result, path)`` is :func:`softloco.viz.movie.animate_result`. They are
imported on first use (viser and Matplotlib load only then).
"""

import importlib

_LAZY = {"view": ("softloco.viz.viewer", "view"), "export": ("softloco.viz.viewer", "export"),
         "animate": ("softloco.viz.movie", "animate_result")}


def __getattr__(name):
    if name not in _LAZY:
        raise AttributeError(f"module 'softloco.viz' has no attribute {name!r}")
    module, attribute = _LAZY[name]
    return getattr(importlib.import_module(module), attribute)
