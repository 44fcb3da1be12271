"""Calibration: parameters chosen so that the metrics reach target values.

SciPy's :func:`~scipy.optimize.differential_evolution` drives it, with ``vectorized=True`` and
``updating='deferred'``: it asks for a whole population at a time, which the engine runs as one
batch of cases on the cluster (as many in parallel as there are workers), and it needs no
gradient (a simulation's metrics are not smooth in its parameters, and a diverged case has no
value). Optuna's ask/tell would do the same with one more dependency; SciPy is already one.

The search runs on the unit cube (each parameter on its own scale, linear or log) with the
study's seed, so it is deterministic: a resumed calibration asks for the same cases again and
finds the finished ones on disk.
"""

import math

import numpy as np

from softloco.study.designs import Case, case_id

#: the objective of a failed case, or of one whose metric is not a finite number
PENALTY = 1e6


def objective(settings, metrics):
    """sum over the targets of ((metric - target) / scale)^2; ``scale`` is the study's
    ``[optimize] scales`` entry, else |target| (else 1). :data:`PENALTY` without metrics."""
    total = 0.0
    for name, target in settings["targets"].items():
        value = (metrics or {}).get(name)
        if not isinstance(value, int | float) or not math.isfinite(value):
            return PENALTY
        scale = settings.get("scales", {}).get(name) or abs(target) or 1.0
        total += ((value - target) / scale) ** 2
    return total


def evaluations(study):
    """The maximum number of cases of the study's optimisation (the progress bar's total)."""
    settings = study.optimize
    size = settings.get("popsize", 10) * len(study.parameters)
    return size * (settings.get("maxiter", 20) + 1)


def calibrate(study, store, run_batch, rerun_failed=False):
    """Run the optimisation; ``run_batch(cases)`` runs the cases not on disk. Returns SciPy's
    OptimizeResult with ``best_case`` (its id) and ``best_values`` ({name: value})."""
    from scipy.optimize import differential_evolution

    settings, parameters = study.optimize, study.parameters
    asked = []

    def batch(points):                   # (dimension, count) points of the unit cube
        cases = [Case(case_id(len(asked) + k, "eval"), "",
                      {p.name: p.from_unit(float(u)) for p, u in zip(parameters, column,
                                                                     strict=True)})
                 for k, column in enumerate(np.atleast_2d(points.T))]
        asked.extend(cases)
        run_batch([case for case in cases if not store.finished(case, rerun_failed)])
        return np.array([objective(settings, store.records[case.id]["metrics"])
                         for case in cases])

    result = differential_evolution(
        batch, [(0.0, 1.0)] * len(parameters), vectorized=True, updating="deferred",
        maxiter=settings.get("maxiter", 20), popsize=settings.get("popsize", 10),
        seed=settings.get("seed", study.seed), tol=settings.get("tol", 0.01), polish=False)
    scores = [objective(settings, store.records[case.id]["metrics"]) for case in asked]
    best = asked[int(np.argmin(scores))]
    result.best_case, result.best_values = best.id, best.values
    return result
