"""First-order sensitivity indices against closed forms."""

import math

import numpy as np
from scipy.stats import qmc

from softloco.study import first_order_indices


def test_a_linear_function_on_a_grid_has_its_exact_indices():
    """y = a x1 + b x2 on a full grid of equally many values of each: S_i = a^2 / (a^2 + b^2)
    times the variance of x_i's values (here both have the same)."""
    values = np.linspace(-1.0, 1.0, 5)
    x = np.array([(u, v) for u in values for v in values])
    y = 3.0 * x[:, 0] - 1.0 * x[:, 1]
    assert np.allclose(first_order_indices(x, y), [0.9, 0.1], rtol=0, atol=1e-14)


def test_the_ishigami_function_from_a_latin_hypercube():
    """Ishigami (a = 7, b = 0.1) on [-pi, pi]^3: S = (0.3139, 0.4424, 0) in closed form
    (Ishigami & Homma 1990); the given-data estimator with 64 bins of 4096 samples is within
    0.03 (its bias is about bins / n = 0.016)."""
    a, b = 7.0, 0.1
    x = qmc.LatinHypercube(d=3, seed=1).random(4096) * 2 * math.pi - math.pi
    y = np.sin(x[:, 0]) + a * np.sin(x[:, 1]) ** 2 + b * x[:, 2] ** 4 * np.sin(x[:, 0])
    variance = a ** 2 / 8 + b * math.pi ** 4 / 5 + b ** 2 * math.pi ** 8 / 18 + 0.5
    exact = [0.5 * (1 + b * math.pi ** 4 / 5) ** 2 / variance, a ** 2 / 8 / variance, 0.0]
    assert np.allclose(first_order_indices(x, y, bins=64), exact, atol=0.03)


def test_a_constant_output_has_no_indices():
    assert np.isnan(first_order_indices(np.eye(3), np.ones(3))).all()


def test_a_grid_study_writes_its_figures_and_indices(tmp_path):
    """The figures of a recorded 3 x 3 grid whose metric is y = 3 x1 - x2 (linear): the
    scatter, the 2-D map and the indices 0.9 and 0.1 in sensitivity.csv."""
    import csv

    from softloco.study import load_study
    from softloco.study.designs import cases
    from softloco.study.figures import write_figures
    from softloco.study.records import Store
    from tests.study.conftest import GRID, write_study

    text = GRID.format(duration=0.1).replace("[0.1, 0.2, 0.3, 0.4]", "[0.1, 0.2, 0.3]").replace(
        "[0.1, 0.2]", "[0.2, 0.3, 0.4]").replace(
        'collect = ["max_kinetic_energy_J", "final_kinetic_energy_J", "steps"]',
        'collect = ["max_kinetic_energy_J"]')
    study = load_study(write_study(tmp_path, text))
    store = Store(study, tmp_path / "out")
    for case in cases(study):
        y = 3 * case.values["angle"] - case.values["mass"]
        store.save(case, {"status": "done", "metrics": {"max_kinetic_energy_J": y},
                          "error": None, "elapsed_s": 0.0, "worker": "here"})
    written = {path.name for path in write_figures(study, store)}
    assert written == {"metrics_vs_parameters.png", "map_angle_mass.png", "sensitivity.csv",
                       "sensitivity.png"}
    with open(tmp_path / "out" / "figures" / "sensitivity.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["metric", "angle", "mass"]
    assert np.allclose([float(v) for v in rows[1][1:]], [0.9, 0.1], atol=1e-6)
