"""The closed-loop hovering MAV (softloco.scenarios.mav_control): the hover holds its set
points from the paper's initial state, a commanded climb rises as the paper's Fig. 5b without
tumbling, the passive twist keeps its amplitude and lag, and bad input names its field."""

import json

import numpy as np
import pytest

from softloco.cli import main
from softloco.errors import ModelError
from softloco.scenarios import mav_hovering as mav
from softloco.scenarios.mav_control import HoverControl, headline
from softloco.spatial.lie import log_so3


def test_hover_holds_pitch_and_altitude_over_twenty_cycles():
    """From the paper's initial state (pitch 0.33 rad, its initial twist), 25 cycles: over the
    20 cycles after the ramp and 4 settling cycles the cycle-averaged pitch stays within 5 deg
    of its set point (0) and the altitude within 1 cm; the tip twist keeps the paper's
    amplitude (about 40 deg) and lags the stroke by 70-100 deg (paper: about 78); the rocking
    within a cycle is what it is (reported, bounded here so that a change shows)."""
    m = mav.run("controlled", cycles=25, control=HoverControl()).metrics
    assert m["status"] == "completed" and m["judged_cycles"] == 20
    assert m["cycle_pitch_max_deviation_deg"] <= 5.0
    assert m["cycle_altitude_max_deviation_m"] <= 0.01
    assert m["pitch_holds"] and m["altitude_holds"]
    assert 35.0 <= m["judged_twist_amplitude_deg"] <= 45.0
    assert 70.0 <= m["judged_twist_phase_lag_deg"] <= 100.0
    assert 2.0 <= m["rocking_mean_deg"] <= 15.0
    assert m["mean_lift_N"] == pytest.approx(m["weight_N"], rel=0.1)   # hovering: lift = weight
    assert m["max_roll_yaw_deg"] < 1e-6                                # mirror symmetry
    assert "holds" in headline(m) and "NOT" not in headline(m)


def test_commanded_climb_rises_as_fig_5b_without_tumbling():
    """A climb of 0.1 m commanded over 0.4 s (10 cycles): the MAV rises about 0.1 m in 0.4 s
    (the paper's Fig. 5b) and its pitch never leaves +-60 deg of upright (no tumble); over the
    cycles judged (after the ramp and 4 settling cycles) its cycle-mean altitude follows the
    commanded ramp within 1 cm and the passive twist keeps the paper's amplitude (about 40 deg)
    while it climbs."""
    m = mav.run("controlled", cycles=10, control=HoverControl(climb=0.1)).metrics
    assert m["rise_at_0.4s_m"] == pytest.approx(0.1, abs=0.02)
    assert m["max_pitch_deviation_deg"] < 60.0
    assert m["judged_cycles"] == 5 and m["cycle_altitude_max_deviation_m"] <= 0.01
    assert 35.0 <= m["judged_twist_amplitude_deg"] <= 45.0


def _cycle_mean_roll_deg(run):
    """Cycle means (deg) of the roll, the base's rotation about n0."""
    time, period = run.trajectory.time, run.parameters.period
    roll = np.degrees([log_so3(g[:3, :3])[1] for g in run.trajectory.base_pose])
    return np.array([roll[(time >= k * period) & (time < (k + 1) * period)].mean()
                     for k in range(int(round(time[-1] / period)))])


def test_roll_feedback_catches_a_roll_kick():
    """The paper's initial state plus a roll rate of 0.5 rad/s about n0, 15 cycles: without
    roll feedback (left-right amplitude difference) the MAV rolls away (beyond 10 deg), with
    it the cycle-mean roll stays within 2 deg."""
    p = mav.parameter_set("controlled", initial_twist=(0.0, 0.0, 0.0245, 0.024, 0.5, 0.0))
    held = mav.run(p, cycles=15, control=HoverControl())
    free = mav.run(p, cycles=15, control=HoverControl(roll_gains=(0.0, 0.0, 0.0)))
    assert np.abs(_cycle_mean_roll_deg(held)).max() < 2.0
    assert np.abs(_cycle_mean_roll_deg(free)).max() > 10.0


def test_zero_gains_fly_the_open_loop_run():
    """A controller with every gain 0 leaves the stroke as imposed: the same flight as the
    open-loop run (its idle states change the adaptive steps, hence the tight tolerances),
    to 1e-8 m and rad over 2 cycles."""
    zero = (0.0, 0.0, 0.0)
    tight = dict(cycles=2, rtol=1e-11, atol=1e-13)
    closed = mav.run("controlled", control=HoverControl(
        altitude_gains=zero, pitch_gains=zero, roll_gains=zero), **tight).trajectory
    open_loop = mav.run("controlled", **tight).trajectory
    assert np.abs(closed.base_pose - open_loop.base_pose).max() < 1e-8
    assert np.abs(closed.q - open_loop.q).max() < 1e-8


def test_bad_controller_settings_name_the_field():
    with pytest.raises(ModelError, match=r"altitude_gains\[1\]"):
        HoverControl(altitude_gains=(1.0, "fast", 0.0))
    with pytest.raises(ModelError, match="pitch_gains"):
        HoverControl(pitch_gains=(1.0, 0.1))
    with pytest.raises(ModelError, match="pitch.*flight envelope"):
        HoverControl(pitch=1.0)
    with pytest.raises(ModelError, match="climb.*flight envelope"):
        HoverControl(climb=0.5, climb_time=0.4)


@pytest.mark.parametrize("options, field", [
    (["--altitude-gains", "8", "abc", "80"], "altitude_gains[1]"),
    (["--pitch-gains", "0.3", "nan", "0"], "pitch_gains[1]"),
    (["--pitch", "45"], "pitch"),
    (["--climb", "1.0"], "climb"),
    (["--tethered"], "--tethered"),
])
def test_command_line_refuses_bad_controller_input(tmp_path, capsys, options, field):
    code = main(["run", "mav-hovering", "--duration", "0.004", "--out", str(tmp_path), *options])
    assert code == 2
    error = capsys.readouterr().err
    assert field in error and "Traceback" not in error


def test_command_line_runs_the_controlled_mav_and_reports_the_headline(tmp_path, capsys):
    """``softloco run mav-hovering`` flies the controlled MAV by default and prints whether its
    headline holds (not judged on a run this short); ``--open-loop`` runs the paper's."""
    assert main(["run", "mav-hovering", "--duration", "0.004", "--no-plots",
                 "--out", str(tmp_path)]) == 0
    assert "headline: not judged" in capsys.readouterr().out
    metrics = json.loads((tmp_path / "mav_hovering_metrics.json").read_text())
    assert metrics["parameters"] == "controlled" and metrics["controlled"] is True
    assert main(["run", "mav-hovering", "--open-loop", "--duration", "0.004", "--no-plots",
                 "--out", str(tmp_path), "--overwrite"]) == 0
    assert "headline" not in capsys.readouterr().out
    metrics = json.loads((tmp_path / "mav_hovering_metrics.json").read_text())
    assert metrics["parameters"] == "calibrated" and "controlled" not in metrics
