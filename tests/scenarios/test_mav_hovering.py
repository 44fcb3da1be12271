"""The hovering MAV scenario (Section 7): model, smoke run, command line, and the physics the
paper reports, on the calibrated parameter set (docs/physics.md#mav-parameters)."""

import json
import math

import numpy as np
import pytest

from softloco.cli import main
from softloco.errors import ModelError
from softloco.scenarios import mav_hovering as mav


def test_model_matches_the_printed_parameters():
    """Masses and inertias of the paper's Section 7 (docs/physics.md#mav-parameters): body 8.6 g with
    I_s = 1.473e-6 and I_a = 2.485e-7 kg m^2; each leading edge rho pi r^2 l = 1.2315 g."""
    p = mav.MavParameters.paper()
    model = mav.build_model(p)
    body = model.body_index("body")
    assert model.body_mass[body] == pytest.approx(8.6e-3)
    assert np.diag(model.body_rotational_inertia[body]) == pytest.approx([1.473e-6, 1.473e-6, 2.485e-7],
                                                                         rel=1e-3)
    edge = 1400.0 * math.pi * 0.002**2 * 0.07
    assert edge == pytest.approx(1.2315e-3, rel=1e-4)
    assert model.total_mass == pytest.approx(8.6e-3 + 2 * edge, rel=1e-6)
    assert model.nv == 4        # two strokes, one torsion mode per wing


def test_bad_parameters_name_the_field():
    with pytest.raises(ModelError, match="shear_modulus"):
        mav.MavParameters(shear_modulus=-1.0)
    with pytest.raises(ModelError, match="parameters"):
        mav.parameter_set("fast")
    with pytest.raises(ModelError, match="wing_model"):
        mav.build_model(mav.MavParameters(), wing_model="fem")


def test_phase_lag_of_known_signals():
    """The phase-lag metric recovers the lag of two synthetic sinusoids."""
    t = np.linspace(0.0, 0.4, 2001)
    stroke = np.cos(2 * math.pi * 25 * t)
    twist = 0.5 * np.cos(2 * math.pi * 25 * t - math.radians(78.0)) + 0.1 * np.cos(2 * math.pi * 75 * t)
    assert mav.phase_lag(t, stroke, twist, 25.0, 0.04) == pytest.approx(78.0, abs=1e-6)


def test_command_line_writes_results_figures_animation_and_metrics(tmp_path, capsys):
    """``softloco run mav-hovering --open-loop`` (the paper's run) on a few milliseconds: every
    output is written and named."""
    code = main(["run", "mav-hovering", "--open-loop", "--duration", "0.004", "--out",
                 str(tmp_path)])
    assert code == 0
    printed = capsys.readouterr().out
    names = ["mav_hovering.h5", "mav_hovering_metrics.json", "mav_angles.png", "mav_position.png",
             "mav_forces.png", "mav_root_torques.png"]
    for name in names:
        assert (tmp_path / name).stat().st_size > 0
        assert name in printed
    animation = list(tmp_path.glob("mav_hovering_animation.*"))
    assert len(animation) == 1 and animation[0].stat().st_size > 0
    metrics = json.loads((tmp_path / "mav_hovering_metrics.json").read_text())
    assert metrics["parameters"] == "calibrated" and metrics["status"] == "completed"


def test_symmetric_flapping_gives_no_lateral_motion():
    """Mirror-symmetric wings and strokes: no lateral drift and no roll or yaw of the body
    (two cycles of the calibrated MAV)."""
    run = mav.run("calibrated", cycles=2)
    pose = run.trajectory.base_pose
    assert np.abs(pose[:, 0, 3]).max() < 1e-9
    # no roll or yaw: the hinge line s0 stays along world x
    assert np.abs(pose[:, 0, 0] - 1.0).max() < 1e-9
    assert np.allclose(run.twist[:, 0], -run.twist[:, 1], atol=1e-9)


@pytest.mark.slow
def test_calibrated_mav_hovers_as_the_paper_reports():
    """Calibrated set, 6 cycles: positive mean lift, twist lagging the stroke by 60-100 deg
    (paper: about 78 deg), a twist amplitude of tens of degrees (paper: about 40). Tethered, the
    wings' mean lift is close to the calibrated MAV's weight."""
    run = mav.run("calibrated", cycles=6)
    m = run.metrics
    assert m["status"] == "completed"
    assert m["mean_lift_N"] > 0.0
    assert 60.0 <= m["twist_phase_lag_deg"] <= 100.0
    assert 25.0 <= m["twist_amplitude_deg"] <= 55.0
    tethered = mav.run("calibrated", cycles=4, tethered=True).metrics
    assert 0.6 * m["weight_N"] <= tethered["mean_lift_N"] <= 1.5 * m["weight_N"]


@pytest.mark.slow
def test_printed_parameters_barely_twist():
    """Paper set: with G = 30 MPa the wing's twist is set by the quasi-static balance of the
    aerodynamic torque against k_tau = G I_p pi^2 / (8 l) = 1.329e-2 N m/rad: a degree or two,
    far from the paper's 40 deg (docs/physics.md#mav-parameters)."""
    p = mav.MavParameters.paper()
    k_tau = p.shear_modulus * math.pi * p.edge_radius**4 / 2 * math.pi**2 / (8 * p.span)
    assert k_tau == pytest.approx(1.329e-2, rel=1e-3)
    run = mav.run(p, cycles=2)
    assert 0.5 <= run.metrics["twist_amplitude_deg"] <= 4.0


@pytest.mark.slow
def test_floating_frame_and_geometrically_exact_wings_fly_alike():
    """The calibrated MAV with its one-mode floating-frame wings and with 10-segment geometrically
    exact wings, 3 cycles: at about 40 deg of twist the two agree on twist amplitude (to 5 %),
    lag (to 3 deg) and mean lift (to 5 %)."""
    ffa = mav.run("calibrated", cycles=3).metrics
    gea = mav.run("calibrated", cycles=3, wing_model="gea", segments=10).metrics
    assert gea["twist_amplitude_deg"] == pytest.approx(ffa["twist_amplitude_deg"], rel=0.05)
    assert gea["twist_phase_lag_deg"] == pytest.approx(ffa["twist_phase_lag_deg"], abs=3.0)
    assert gea["mean_lift_N"] == pytest.approx(ffa["mean_lift_N"], rel=0.05)
