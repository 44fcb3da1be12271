"""The cases of a study's design: an explicit list, a full grid, or samples of the parameters'
ranges (uniform random, Latin hypercube or scrambled Sobol, :mod:`scipy.stats.qmc`)."""

import itertools
from dataclasses import dataclass

import numpy as np
from scipy.stats import qmc


@dataclass(frozen=True)
class Case:
    """One run of a study: its ``id`` (``case-0007``: the name of its files), a ``label`` and
    its ``values`` {parameter name: value} (a parameter a list case leaves out keeps the
    target's default)."""

    id: str
    label: str
    values: dict


def case_id(index, prefix="case"):
    return f"{prefix}-{index:04d}"


def cases(study):
    """The :class:`Case` list of a study's design (not of an optimisation, whose cases the
    optimiser asks for)."""
    names = [p.name for p in study.parameters]
    if study.design == "list":
        rows = [(label, values) for label, values in study.cases]
    elif study.design == "grid":
        rows = [(None, dict(zip(names, combination, strict=True)))
                for combination in itertools.product(*(p.grid() for p in study.parameters))]
    else:
        rows = [(None, dict(zip(names, point, strict=True))) for point in sample(study)]
    return [Case(case_id(k), label or _label(values), values)
            for k, (label, values) in enumerate(rows)]


def _label(values):
    return ", ".join(f"{name} = {value:.6g}" if isinstance(value, float) else f"{name} = {value}"
                     for name, value in values.items())


def unit_samples(kind, count, dimension, seed):
    """(count, dimension) points in the unit cube: 'random' (uniform), 'lhs' (Latin
    hypercube) or 'sobol' (scrambled; ``count`` a power of 2)."""
    if kind == "random":
        return np.random.default_rng(seed).random((count, dimension))
    if kind == "lhs":
        return qmc.LatinHypercube(d=dimension, seed=seed).random(count)
    return qmc.Sobol(d=dimension, scramble=True, seed=seed).random_base2(
        int(count).bit_length() - 1)


def sample(study):
    """The sampled parameter values (lists of floats, one per case) of a random, lhs or sobol
    design, each parameter on its scale."""
    unit = unit_samples(study.design, study.samples, len(study.parameters), study.seed)
    return [[p.from_unit(u) for p, u in zip(study.parameters, point, strict=True)]
            for point in unit]


def target_values(study, values):
    """{path: value} of a case's {name: value} (what the target sets)."""
    paths = {p.name: p.path for p in study.parameters}
    return {paths[name]: value for name, value in values.items()}
