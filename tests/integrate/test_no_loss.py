"""No loss of data: an exception inside a run keeps every sample computed before it, in the
error's trajectory and in the output file, and the checkpoint written then resumes to exactly
the uninterrupted run."""

import numpy as np
import pytest

import softloco
import softloco.integrate.runner
from softloco.integrate import Harmonic
from softloco.scenarios.floating_chain import floating_chain_model
from tests.integrate.test_conservation import chain_state

SERIES = ("time", "base_pose", "base_twist", "base_acceleration", "q", "dq", "ddq",
          "joint_torque", "body_wrench", "spatial_momentum", "kinetic_energy")


class Late:
    """A load (drag with a report) that raises once t passes ``after`` or at its evaluation
    number ``at_call`` (counting from 1); report() raises at sample time ``report_after``."""

    def __init__(self, after=np.inf, at_call=0, report_after=np.inf):
        self.after, self.at_call, self.report_after, self.calls = after, at_call, report_after, 0

    def wrenches(self, t, model, poses, body_twists, q, dq):
        self.calls += 1
        if t > self.after or self.calls == self.at_call:
            raise RuntimeError("boom")
        return -0.05 * body_twists, None

    def report(self, t, model, poses, body_twists, q, dq):
        if t > self.report_after:
            raise RuntimeError("report boom")
        return {"speed": np.array(np.sum(body_twists * body_twists))}


#: the step of the fixed-step methods run here (s)
FIXED_DT = {"verlet": 1e-3}


def run(load, output=None, resume=False, method="dop853"):
    model = floating_chain_model()
    return softloco.simulate(model, chain_state(model), 1.0, method=method, rtol=1e-8,
                             dt=FIXED_DT.get(method), samples=101, max_step=0.02, loads=(load,),
                             motions={"left0": Harmonic(0.2, 2.0, ramp=0.5)},
                             output=output, resume=resume)


def assert_same(trajectory, reference, k=None):
    k = len(reference) if k is None else k
    assert len(trajectory) == k
    for name in SERIES:
        assert np.array_equal(getattr(trajectory, name), getattr(reference, name)[:k]), name
    if k:   # (no sample, no report)
        assert np.array_equal(trajectory.load_reports["speed"],
                              reference.load_reports["speed"][:k])


def failed(load, path, method="dop853"):
    with pytest.raises(RuntimeError) as info:
        run(load, path, method=method)
    return info.value.trajectory


@pytest.fixture(scope="module")
def reference():
    return {method: run(Late(), method=method) for method in ("dop853", "radau", "verlet")}


@pytest.fixture
def short_chunks(monkeypatch):
    """Return to Python every few steps, as a long run does every 0.1 s."""
    monkeypatch.setattr(softloco.integrate.runner, "CHUNK_SECONDS", 1e-6)


def test_issue_reproducer_keeps_the_chunk_and_resumes_to_the_full_run(tmp_path, reference):
    """The issue's case (chunks of 0.1 s of wall time, here the whole run): a load raising at
    t > 0.6 s. Every sample up to the step that raised
    is kept (with max_step 0.02 s: all samples before 0.58 s), in the error and in the file,
    and resuming from that file completes with the uninterrupted run's samples, no zeros."""
    path = tmp_path / "run.h5"
    kept = failed(Late(after=0.6), path)
    assert kept.status == "diverged" and "boom" in kept.message
    assert len(kept) >= np.count_nonzero(reference["dop853"].time <= 0.58)
    assert_same(kept, reference["dop853"], len(kept))
    assert_same(softloco.load_result(path), reference["dop853"], len(kept))
    resumed = run(Late(), path, resume=True)
    assert resumed.status == "completed"
    assert not np.any(np.all(resumed.base_pose == 0.0, axis=(1, 2)))
    assert_same(resumed, reference["dop853"])
    assert resumed.statistics.steps == reference["dop853"].statistics.steps


@pytest.mark.usefixtures("short_chunks")
@pytest.mark.parametrize("method", ["dop853", "radau", "verlet"])
@pytest.mark.parametrize("at_call", [1, 2, 3, 40, 157, 311, 700])
def test_a_failure_at_any_evaluation_resumes_to_the_full_run(tmp_path, reference, method,
                                                             at_call):
    """Whatever evaluation raises (the start, a sample, a trial stage, a Jacobian column, a
    Verlet step's midpoint), the file written then resumes to the uninterrupted run; nothing
    before the failure is lost."""
    path = tmp_path / "run.h5"
    kept = failed(Late(at_call=at_call), path, method)
    assert_same(kept, reference[method], len(kept))
    assert_same(run(Late(), path, resume=True, method=method), reference[method])


@pytest.mark.usefixtures("short_chunks")
def test_a_failing_report_keeps_the_reported_samples(tmp_path, reference):
    path = tmp_path / "run.h5"
    kept = failed(Late(report_after=0.5), path)
    assert np.count_nonzero(reference["dop853"].time <= 0.5) == len(kept)
    assert_same(kept, reference["dop853"], len(kept))
    assert_same(run(Late(), path, resume=True), reference["dop853"])
