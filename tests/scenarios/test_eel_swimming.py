"""Active anguilliform swimming (softloco run eel-swimming) against independent theory:
Lighthill's (1960) small-amplitude elongated-body theory (zero-thrust speed, Froude efficiency)
and the energy balance of the model's own equations (eqs. 43-48 in still water); the body
profile, the shipped model file, the command line and bad input."""

import json
import math

import numpy as np
import pytest

from softloco.bodies import AnguilliformHeight, AnguilliformWidth
from softloco.cli import main
from softloco.errors import ModelError
from softloco.io.modelfile import load_model_file
from softloco.scenarios import eel_swimming as eel
from softloco.scenarios.files import scenario_file

#: nominal amplitudes H / L of the small-amplitude study, and the two forward speeds (m/s) of
#: the thrust law at each (bracketing the zero-thrust speed, about 0.70 m/s)
AMPLITUDES = (0.01, 0.02, 0.04)
SPEEDS = (0.64, 0.74)


def _straight_run(amplitude, speed):
    """No drag, started straight at ``speed``, the wave ramped in over the first cycle, the
    metrics over the next two. A dense body (8000 kg/m^3; Lighthill's theory holds for any
    density) keeps the recoil small and slows the Munk yaw divergence of a straight body in
    an ideal fluid, so that the cycle means are those of the periodic motion. Without the
    couple of eq. 48, which classical elongated-body theory does not have (with it, the
    zero-thrust speed is 3.8 % lower at eps = 0.005: docs/eel-swimming.md)."""
    p = eel.EelParameters(amplitude=amplitude, density=8000.0)
    return eel.run(p, cycles=3, measure_cycles=2, segments=16, gauss_points=4, drag=False,
                   flow_couple="none",
                   initial_speed=speed, rtol=1e-9, atol=1e-12, samples_per_cycle=40).metrics


@pytest.fixture(scope="module")
def small_amplitude():
    """{amplitude: (metrics at SPEEDS[0], metrics at SPEEDS[1])}."""
    return {amplitude: tuple(_straight_run(amplitude, U) for U in SPEEDS)
            for amplitude in AMPLITUDES}


def _zero_thrust(pair):
    """The self-propelled speed U* where the cycle-mean thrust of the two runs, fitted by
    Lighthill's law T = a - b U^2, vanishes; and Lighthill's zero-thrust speed
    sqrt(<h_t^2>/<h_x^2>) of the tail's motion interpolated linearly in U to U*."""
    (U1, T1, L1), (U2, T2, L2) = ((m["speed_m_s"], m["mean_thrust_N"],
                                   m["lighthill_zero_thrust_speed_m_s"]) for m in pair)
    b = (T1 - T2) / (U2**2 - U1**2)
    speed = math.sqrt((T1 + b * U1**2) / b)
    return speed, L1 + (L2 - L1) * (speed - U1) / (U2 - U1)


def test_self_propelled_speed_converges_to_lighthills_zero_thrust_speed(small_amplitude):
    """U* / U_L - 1 = c eps^2 + d: the model's large-amplitude terms vanish as the square of
    the amplitude eps = H / L. Measured (16 segments): 2.3e-3, 3.9e-3, 1.04e-2, 3.78e-2 at eps
    = 0.005, 0.01, 0.02, 0.04 (order 1.86 between the last two, c = 22); the limit d = 1.8e-3
    is the fit of T(U) over the speed bracket (1.9e-3 with (0.64, 0.74) m/s, 2e-4 with (0.56,
    0.64)), not the physics. Tolerances: order 2 +- 0.3, |d| < 3e-3, a gap at eps = 0.01 below
    6e-3 and at 0.04 above 3 |d| (a trend, not noise)."""
    gaps = np.array([_zero_thrust(small_amplitude[a])[0] / _zero_thrust(small_amplitude[a])[1]
                     - 1.0 for a in AMPLITUDES])
    order = math.log(gaps[2] / gaps[1]) / math.log(AMPLITUDES[2] / AMPLITUDES[1])
    c, d = np.polyfit(np.square(AMPLITUDES), gaps, 1)
    assert order == pytest.approx(2.0, abs=0.3)
    assert abs(d) < 3e-3
    assert abs(gaps[0]) < 6e-3
    assert gaps[2] > 3 * abs(d)


def test_froude_efficiency_tends_to_lighthills(small_amplitude):
    """eta = U T / (U T + E) from the tail wrench and the wake power against Lighthill's
    1 - <w^2> / (2 <w h_t>) of the tail's motion (which is (1 + U/V)/2 for a tail moving as a
    pure wave of speed V; the recoil and the growing envelope make it differ here), at the
    slower speed of the thrust law (0.64 m/s, where the thrust is positive). The gap shrinks as
    eps^2 (measured 5.3e-4, 2.5e-3, 1.08e-2, 4.7e-2 at eps = 0.005 to 0.04: order 2.1 to 2.3;
    tolerance: order 2 +- 0.3); its limit from a fit linear in eps^2 is -7.9e-4 (the eps^4
    terms; tolerance 1.5e-3), and it is below 3e-3 at eps = 0.01."""
    gaps = np.array([small_amplitude[a][0]["froude_efficiency"]
                     - small_amplitude[a][0]["lighthill_froude_efficiency"]
                     for a in AMPLITUDES])
    order = math.log(gaps[2] / gaps[1]) / math.log(AMPLITUDES[2] / AMPLITUDES[1])
    _, limit = np.polyfit(np.square(AMPLITUDES), gaps, 1)
    assert order == pytest.approx(2.0, abs=0.3)
    assert abs(limit) < 1.5e-3
    assert abs(gaps[0]) < 3e-3


@pytest.fixture(scope="module")
def full_gait():
    """The balances (with their rates) of 1.25 cycles of the full gait from rest, with drag and
    internal damping, 12 segments."""
    run = eel.run(eel.EelParameters(), cycles=1.25, segments=12, samples_per_cycle=24)
    return eel.balances(run.model, run.loads, run.trajectory, rates=True)


def test_actuation_power_is_the_wake_the_stored_energy_and_the_dissipation(full_gait):
    """Power balance of eqs. 43-48 in still water, at every sample and term by term: the
    actuators' power sum tau dq equals d/dt (body kinetic + elastic + fluid added-mass kinetic
    energy) + internal damping + wake (eq. 44) + resistive drag. The energy rates are central
    differences of the energies along the recorded accelerations (no integration error enters):
    measured 1.7e-9 of the mean power; tolerance 1e-6 of it."""
    power = full_gait
    stored = power["kinetic_rate"] + power["elastic_rate"] + power["fluid_rate"]
    losses = power["internal"] + power["wake"] + power["drag"]
    scale = np.abs(power["actuation"]).mean()
    assert np.all(power["wake"] >= 0) and np.all(power["drag"] >= 0)
    assert power["drag"].max() > 1e-2 * scale and power["wake"].max() > 1e-2 * scale
    assert np.abs(power["actuation"] - stored - losses).max() < 1e-6 * scale


def test_momentum_of_body_and_fluid_impulse_changes_by_the_propulsive_and_drag_forces(full_gait):
    """Momentum balance behind the thrust metric: d/dt (body momentum + fluid impulse sum w R
    (A eta)_f) = propulsive force + drag, at every sample (world axes), the rate by central
    differences along the recorded accelerations. Measured 1.8e-8 of the largest force;
    tolerance 1e-6 of it. The propulsive force differs from the tail wrench by the couple of
    eq. 48 (derived): in the steady default run the tail gives 8.08 mN, the propulsive force
    7.00 mN, which the mean axial drag balances to 5e-8 N."""
    balance = full_gait
    scale = np.abs(balance["propulsion"]).max()
    residual = balance["momentum_rate"] - balance["propulsion"] - balance["drag_force"]
    assert np.abs(balance["drag_force"]).max() > 1e-2 * scale
    assert np.abs(residual).max() < 1e-6 * scale


def test_anguilliform_profile():
    """Kern and Koumoutsakos's outline: head half-width w_h L at w_h L, w_t L at s_t L, the
    fin's 0.08 L at 0.51 L, 0.08 sqrt(1 - (0.49/0.51)^2) L at the tail, the tip floor."""
    width, height = AnguilliformWidth(0.3), AnguilliformHeight(0.3)
    assert width(0.04 * 0.3) == pytest.approx(0.04 * 0.3, rel=1e-12)
    assert width(0.95 * 0.3) == pytest.approx(0.01 * 0.3, rel=1e-12)
    assert width(0.0) == pytest.approx(0.002 * 0.3) and width(0.3) == pytest.approx(0.002 * 0.3)
    assert height(0.51 * 0.3) == pytest.approx(0.08 * 0.3, rel=1e-12)
    assert height(0.3) == pytest.approx(0.08 * 0.3 * math.sqrt(1 - (0.49 / 0.51) ** 2))
    with pytest.raises(ModelError, match="tail_start"):
        AnguilliformWidth(0.3, tail_start=1.2)


def test_shipped_model_file_is_the_scenario():
    spec = load_model_file(scenario_file("eel-swimming"))
    p = eel.EelParameters()
    model = eel.build_model(p)
    assert spec.model.nb == model.nb == 30
    assert spec.model.total_mass == pytest.approx(model.total_mass, rel=1e-12)
    assert spec.motions[eel.BEAM].describe() == p.wave().describe()
    assert spec.duration == pytest.approx(12 * p.period)
    assert [type(load).__name__ for load in spec.loads] == ["ElongatedBodyHydrodynamics",
                                                             "ResistiveDrag"]


@pytest.mark.parametrize("field, value", [("amplitude", -0.1), ("wavelength", 0.0),
                                          ("frequency", -2.0), ("length", 0.0)])
def test_bad_parameters_name_the_field(field, value):
    with pytest.raises(ModelError, match=field):
        eel.EelParameters(**{field: value})


@pytest.mark.parametrize("option, value", [("--amplitude", "-1"), ("--wavelength", "0"),
                                           ("--friction-coefficient", "-0.1")])
def test_command_line_bad_input_exits_2_naming_the_field(tmp_path, capsys, option, value):
    code = main(["run", "eel-swimming", option, value, "--no-plots", "--out", str(tmp_path)])
    assert code == 2
    err = capsys.readouterr().err
    assert option.removeprefix("--").replace("-", "_") in err and "Traceback" not in err


def test_command_line_writes_everything(tmp_path, capsys):
    code = main(["run", "eel-swimming", "--cycles", "0.5", "--segments", "8",
                 "--out", str(tmp_path)])
    assert code == 0
    printed = capsys.readouterr().out
    for name in ["eel_swimming.h5", "eel_swimming_metrics.json", "eel_midlines.png",
                 "eel_speed.png", "eel_power.png"]:
        assert (tmp_path / name).stat().st_size > 0
        assert name in printed
    assert len(list(tmp_path.glob("eel_swimming_animation.*"))) == 1
    metrics = json.loads((tmp_path / "eel_swimming_metrics.json").read_text())
    for key in ["speed_m_s", "speed_body_lengths_per_cycle", "slip_U_over_V", "strouhal",
                "tail_amplitude_m", "mean_actuation_power_W", "mean_wake_power_W",
                "cost_of_transport", "froude_efficiency"]:
        assert key in metrics
    assert metrics["status"] == "completed"
