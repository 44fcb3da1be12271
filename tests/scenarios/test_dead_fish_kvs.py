"""The dead-fish scenario (Section 8): the surrogate profile, a smoke run, the command line,
and the physics the paper reports: upstream motion in the street, downstream drift without it."""

import json
import math

import numpy as np
import pytest

from softloco.cli import main
from softloco.errors import ModelError
from softloco.scenarios import dead_fish_kvs as fish


def test_surrogate_profile_masses():
    """docs/physics.md#a6-fish-profile: about 40 g of body and 84 g of lateral added mass (rho pi b^2)."""
    p = fish.FishParameters()
    X = np.linspace(0.0, p.length, 20001)
    body = np.trapezoid(p.density * math.pi * p.half_width(X) * p.half_height(X), X)
    added = np.trapezoid(p.fluid_density * math.pi * p.half_height(X) ** 2, X)
    assert body == pytest.approx(0.0404, rel=0.01)
    assert added == pytest.approx(0.0836, rel=0.01)
    model = fish.build_model(p)
    assert model.total_mass == pytest.approx(body, rel=2e-3)
    assert model.nb == 50 and model.nv == 49


def test_street_timings():
    """v_c = 0.4757 m/s and omega_s = 14.37 rad/s (docs/physics.md#dead-fish-parameters)."""
    p = fish.FishParameters()
    assert p.vortex_speed == pytest.approx(0.4757, abs=1e-4)
    assert p.passage_frequency == pytest.approx(14.37, abs=0.01)


def test_bad_parameters_name_the_field():
    with pytest.raises(ModelError, match="core_radius"):
        fish.FishParameters(core_radius=0.0)
    with pytest.raises(ModelError, match="peak_at"):
        fish.FishParameters(peak_at=0.9)


def test_command_line_writes_everything(tmp_path, capsys):
    code = main(["run", "dead-fish-kvs", "--duration", "0.02", "--segments", "10",
                 "--out", str(tmp_path)])
    assert code == 0
    printed = capsys.readouterr().out
    for name in ["dead_fish_kvs.h5", "dead_fish_kvs_metrics.json", "fish_snapshots.png",
                 "fish_head_trajectory.png", "fish_lateral_oscillation.png"]:
        assert (tmp_path / name).stat().st_size > 0
        assert name in printed
    assert len(list(tmp_path.glob("dead_fish_kvs_animation.*"))) == 1
    metrics = json.loads((tmp_path / "dead_fish_kvs_metrics.json").read_text())
    assert metrics["vortices"] is True and metrics["status"] == "completed"


def test_uniform_stream_aligned_body_stays_put_without_drag():
    """The elongated-body theory is inviscid: a straight body aligned with a uniform stream feels
    no force, so without drag it does not move (the control needs the drag to drift)."""
    run = fish.run(duration=0.2, vortices=False, segments=10)
    assert np.abs(run.centre_line - run.centre_line[0]).max() < 1e-9


@pytest.mark.slow
def test_fish_goes_upstream_in_the_street_and_downstream_without_it():
    """Paper resolution (50 segments, 6 Gauss points, 64 vortices), 5 vortex periods from rest.
    The paper's inviscid model in the street: the nose moves upstream (-x) and stays in the wake
    (|y| of the nose below twice the row gap D). The control in the uniform stream needs
    a dissipative load to move at all (see the test above): with resistive drag it drifts
    downstream, and the same drag in the street carries it downstream less far."""
    street = fish.run(periods=5)
    assert street.metrics["status"] == "completed"
    assert street.metrics["upstream_displacement_m"] > 0.05
    assert np.abs(street.centre_line[:, 0, 1]).max() < 2 * street.parameters.gap
    control = fish.run(periods=5, vortices=False, drag=True)
    assert control.metrics["upstream_displacement_m"] < 0.0
    street_with_drag = fish.run(periods=5, drag=True)
    assert (street_with_drag.metrics["upstream_displacement_m"]
            > control.metrics["upstream_displacement_m"] + 0.05)


def test_command_line_bad_input_names_the_field_without_a_traceback(tmp_path, capsys):
    code = main(["run", "dead-fish-kvs", "--segments", "0", "--no-plots", "--out", str(tmp_path)])
    assert code == 2
    assert "segments = 0" in capsys.readouterr().err
