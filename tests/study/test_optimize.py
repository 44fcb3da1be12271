"""A calibration on the cluster: the arm's mass found from the largest kinetic energy that a
known mass gives, and a resumed calibration that runs nothing again."""

from softloco.study import load_study, run_study
from tests.study.conftest import PENDULUM, write_study
from tests.study.test_engine import serial_trajectory

CALIBRATION = """\
format = "softloco-study 1"
name = "calibration"

[target]
model = "pendulum.toml"
options = {{ "simulation.duration" = 0.3 }}

[parameters.mass]
path = "bodies.arm.mass"
low = 0.05
high = 0.3

[design]
kind = "optimize"

[optimize]
targets = {{ max_kinetic_energy_J = {target!r} }}
popsize = 6
maxiter = 12
seed = 2
tol = 1e-6
"""


def test_differential_evolution_finds_the_mass_on_the_cluster(tmp_path, cluster):
    target = float(serial_trajectory(0.3, 0.15, 0.3).kinetic_energy.max())
    path = write_study(tmp_path, CALIBRATION.format(target=target))
    (tmp_path / "pendulum.toml").write_text(PENDULUM)
    result = run_study(path, out=tmp_path / "out", client=cluster.client, progress=False)
    assert abs(result.optimum.best_values["mass"] - 0.15) < 2e-3
    assert result.run == len(result.records) and result.count("done") == result.run
    assert (tmp_path / "out" / "figures" / "convergence.png").exists()
    again = run_study(load_study(path), out=tmp_path / "out", client=cluster.client,
                      progress=False, figures=False)
    assert again.run == 0 and again.optimum.best_values == result.optimum.best_values
