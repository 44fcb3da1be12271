"""A study's summary figures and first-order sensitivity indices.

Written into ``out/figures``: each metric against each numeric parameter
(``metrics_vs_parameters.png``); for a grid, a 2-D map of each metric over each pair of
parameters (``map_A_B.png``, averaged over the other parameters); for an optimisation, its
convergence (``convergence.png``); for a grid or a sampled design, the first-order
sensitivity indices of each metric (``sensitivity.csv``, ``sensitivity.png``).
"""

import csv
import itertools
import math

import numpy as np

from softloco.study.optimize import objective
from softloco.study.records import finite


def first_order_indices(x, y, bins=None):
    """First-order (main-effect) Sobol indices S_i = Var(E[y | x_i]) / Var(y) of the samples
    ``x`` (n, d) and ``y`` (n,), from the data alone: the conditional means over the distinct
    values of x_i (``bins`` None: a full grid, exact for it), or over ``bins`` equal-count
    bins of x_i (a sampled design; biased up by about bins / n). (d,) array; NaN where y does
    not vary."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    total = ((y - y.mean()) ** 2).sum()
    out = np.full(x.shape[1], math.nan)
    if total <= 0:
        return out
    for i in range(x.shape[1]):
        if bins is None:
            groups = np.unique(x[:, i], return_inverse=True)[1]
        else:
            groups = np.minimum((np.argsort(np.argsort(x[:, i])) * bins) // len(y), bins - 1)
        counts = np.bincount(groups)
        means = np.bincount(groups, weights=y) / np.maximum(counts, 1)
        out[i] = (counts * (means - y.mean()) ** 2).sum() / total
    return out


def _numeric(rows, names):
    """The names whose values are finite numbers in every row (and that vary)."""
    return [name for name in names
            if rows and all(finite(row.get(name)) for row in rows)
            and len({row[name] for row in rows}) > 1]


def write_figures(study, store):
    """The summary figures of ``study`` from the records of ``store``; returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    folder = store.out / "figures"
    folder.mkdir(exist_ok=True)
    rows = [row for row in store.rows() if row["status"] == "done"]
    parameters = _numeric(rows, [p.name for p in study.parameters])
    metrics = _numeric(rows, store.metric_names())
    written = []
    if parameters and metrics:
        written.append(_scatter(rows, parameters, metrics, folder / "metrics_vs_parameters.png"))
    if study.design == "grid":
        for a, b in itertools.combinations(parameters, 2):
            written.append(_map(rows, a, b, metrics, folder / f"map_{a}_{b}.png"))
    if study.design in ("grid", "random", "lhs", "sobol") and parameters and metrics:
        written += _sensitivity(study, rows, parameters, metrics, folder)
    if study.design == "optimize":
        written.append(_convergence(study, store, folder / "convergence.png"))
    return written


def _grid(count, columns, size=2.6):
    import matplotlib.pyplot as plt

    rows = math.ceil(count / columns)
    figure, axes = plt.subplots(rows, columns, figsize=(size * columns, size * rows),
                                squeeze=False, constrained_layout=True)
    for axis in axes.flat[count:]:
        axis.set_visible(False)
    return figure, axes


def _save(figure, path):
    import matplotlib.pyplot as plt

    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def _scatter(rows, parameters, metrics, path):
    figure, axes = _grid(len(metrics) * len(parameters), len(parameters))
    for (m, metric), (p, parameter) in itertools.product(enumerate(metrics),
                                                         enumerate(parameters)):
        axis = axes[m, p]
        axis.plot([row[parameter] for row in rows], [row[metric] for row in rows], "o", ms=3)
        axis.set_xlabel(parameter)
        axis.set_ylabel(metric)
    return _save(figure, path)


def _map(rows, a, b, metrics, path):
    xs, ys = sorted({row[a] for row in rows}), sorted({row[b] for row in rows})
    figure, axes = _grid(len(metrics), min(3, len(metrics)), size=3.2)
    for axis, metric in zip(axes.flat, metrics, strict=False):
        grid = np.full((len(ys), len(xs)), math.nan)
        for i, j in itertools.product(range(len(ys)), range(len(xs))):
            values = [row[metric] for row in rows if row[a] == xs[j] and row[b] == ys[i]]
            grid[i, j] = np.mean(values) if values else math.nan
        mesh = axis.pcolormesh(range(len(xs)), range(len(ys)), grid, shading="nearest")
        axis.set_xticks(range(len(xs)), [f"{x:.3g}" for x in xs], rotation=45)
        axis.set_yticks(range(len(ys)), [f"{y:.3g}" for y in ys])
        axis.set(xlabel=a, ylabel=b, title=metric)
        figure.colorbar(mesh, ax=axis)
    return _save(figure, path)


def _sensitivity(study, rows, parameters, metrics, folder):
    """sensitivity.csv (metric, then S_i per parameter) and its bar chart."""
    x = [[row[p] for p in parameters] for row in rows]
    bins = None if study.design == "grid" else max(2, int(math.sqrt(len(rows))))
    indices = {metric: first_order_indices(x, [row[metric] for row in rows], bins)
               for metric in metrics}
    with open(folder / "sensitivity.csv", "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(["metric", *parameters])
        for metric, values in indices.items():
            writer.writerow([metric, *(f"{v:.6g}" for v in values)])
    figure, axes = _grid(len(metrics), min(3, len(metrics)), size=3.2)
    for axis, (metric, values) in zip(axes.flat, indices.items(), strict=False):
        axis.bar(parameters, np.nan_to_num(values))
        axis.set(title=metric, ylim=(0, 1), ylabel="first-order index")
        axis.tick_params(axis="x", rotation=45)
    return [folder / "sensitivity.csv", _save(figure, folder / "sensitivity.png")]


def _convergence(study, store, path):
    import matplotlib.pyplot as plt

    records = [store.records[k] for k in sorted(store.records)]
    scores = [objective(study.optimize, record["metrics"]) for record in records]
    figure, axis = plt.subplots(figsize=(6, 3.5), constrained_layout=True)
    axis.semilogy(scores, ".", ms=3, label="case")
    axis.semilogy(np.minimum.accumulate(scores), "-", label="best so far")
    axis.set(xlabel="evaluation", ylabel="objective (sum of squared relative errors)")
    axis.legend()
    return _save(figure, path)
