"""Result files: write, read back, CSV; Ctrl-C and resume from a checkpoint."""

import csv
import signal

import h5py
import numpy as np
import pytest

import softloco
import softloco.integrate.runner
from softloco.integrate import PD, Harmonic
from softloco.scenarios.floating_chain import floating_chain_model
from tests.integrate.test_conservation import chain_state


class Drag:
    """Linear drag on every body, with a report: a load exercising the Python path."""

    def wrenches(self, t, model, poses, body_twists, q, dq):
        return -0.05 * body_twists, None

    def report(self, t, model, poses, body_twists, q, dq):
        return {"drag_power": np.array(-0.05 * np.sum(body_twists * body_twists))}


class CtrlC(Drag):
    """Drag that sends SIGINT (a Ctrl-C) to the process once t passes ``at``."""

    def __init__(self, at):
        self.at, self.sent = at, False

    def wrenches(self, t, model, poses, body_twists, q, dq):
        if t > self.at and not self.sent:
            self.sent = True
            signal.raise_signal(signal.SIGINT)
        return super().wrenches(t, model, poses, body_twists, q, dq)


def run(loads=None, rtol=1e-8, **options):
    model = floating_chain_model()
    return softloco.simulate(model, chain_state(model), 1.0, rtol=rtol, samples=51,
                             motions={"left0": Harmonic(0.2, 2.0, ramp=0.5)},
                             torques={"right1": PD(0.05, 0.01, ki=0.2)},
                             loads=(Drag(),) if loads is None else loads,
                             **options)


def test_write_read_back_and_csv(tmp_path):
    """Every series, report, statistic and the metadata survive an HDF5 round trip; the file
    is plain HDF5 (read with h5py alone) and the CSV has one row per sample."""
    trajectory = run()
    path = trajectory.save(tmp_path / "run.h5")
    back = softloco.load_result(path)
    for name in ("time", "base_pose", "base_twist", "q", "dq", "ddq", "joint_torque",
                 "body_wrench", "spatial_momentum", "kinetic_energy", "controller_state"):
        assert np.array_equal(getattr(back, name), getattr(trajectory, name)), name
    assert back.controller_names == trajectory.controller_names == ("right1.integral",)
    assert np.array_equal(back.load_reports["drag_power"], trajectory.load_reports["drag_power"])
    assert back.statistics == trajectory.statistics and back.status == "completed"
    assert back.metadata["integrator"]["method"] == "dop853"
    assert back.metadata["softloco_version"] == softloco.__version__
    assert back.metadata["parameters"]["laws"]["motions"]["left0"]["law"] == "Harmonic"
    with h5py.File(path, "r") as f:
        assert f["series/q"].shape == (51, 8) and f["series/q"].attrs["unit"].decode() == "rad or m"
    rows = list(csv.reader(open(trajectory.to_csv(tmp_path / "run.csv"))))
    assert len(rows) == 52 and "q[left0]" in rows[0] and "kinetic_energy" in rows[0]
    column = rows[0].index("q[left0]")
    assert np.allclose([float(r[column]) for r in rows[1:]], trajectory.q[:, 0])
    column = rows[0].index("controller_state[right1.integral]")
    assert np.allclose([float(r[column]) for r in rows[1:]], trajectory.controller_state[:, 0])


def test_ctrl_c_returns_what_was_computed_and_resume_matches(tmp_path, monkeypatch):
    """A Ctrl-C at t = 0.4 s returns the samples so far (status "interrupted") and saves a
    checkpoint; resuming gives exactly the trajectory of an uninterrupted run."""
    reference = run()
    # return to Python every few steps, as a long run does every 0.1 s
    monkeypatch.setattr(softloco.integrate.runner, "CHUNK_SECONDS", 1e-6)
    path = tmp_path / "run.h5"
    partial = run(loads=(CtrlC(0.4),), output=path)
    assert partial.status == "interrupted" and 0 < len(partial) < len(reference)
    assert np.array_equal(partial.q, reference.q[:len(partial)])
    resumed = run(loads=(CtrlC(2.0),), output=path, resume=True)
    assert resumed.status == "completed" and len(resumed) == len(reference)
    for name in ("q", "dq", "base_pose", "joint_torque", "body_wrench", "controller_state"):
        assert np.array_equal(getattr(resumed, name), getattr(reference, name)), name
    assert resumed.statistics.steps == reference.statistics.steps
    assert np.array_equal(resumed.load_reports["drag_power"], reference.load_reports["drag_power"])


def test_resume_refuses_another_run(tmp_path):
    path = tmp_path / "run.h5"
    run(output=path)
    with pytest.raises(softloco.SoftlocoError, match="another run"):
        run(output=path, resume=True, rtol=1e-7)


def test_load_result_names_a_bad_file(tmp_path):
    bad = tmp_path / "bad.h5"
    bad.write_text("not hdf5")
    with pytest.raises(softloco.SoftlocoError, match="bad.h5"):
        softloco.load_result(bad)
