"""The output path is checked before the run; a result is never lost at write time; no
temporary file is left behind."""

import os

import h5py
import numpy as np
import pytest

import softloco
import softloco.io.results
from softloco.scenarios.floating_chain import floating_chain_model
from tests.integrate.test_conservation import chain_state
from tests.unit.expect import expect


class Counting:
    """A load that counts its evaluations (and raises at ``fail_at``)."""

    def __init__(self, fail_at=0):
        self.calls, self.fail_at = 0, fail_at

    def wrenches(self, t, model, poses, body_twists, q, dq):
        self.calls += 1
        if self.calls == self.fail_at:
            raise RuntimeError("boom")
        return None, None


def run(output, load=None, **options):
    model = floating_chain_model()
    return softloco.simulate(model, chain_state(model), 0.2, rtol=1e-6, samples=21,
                             loads=(load or Counting(),), output=output, **options)


def leftovers(folder):
    return [name for name in os.listdir(folder) if name.endswith(".tmp")]


def test_a_missing_folder_is_refused_before_the_run(tmp_path):
    load = Counting()
    expect(softloco.OutputError, lambda: run(tmp_path / "no_such_dir" / "run.h5", load),
           "output = ", "no_such_dir", "does not exist")
    assert load.calls == 0


@pytest.mark.parametrize("kind", ["text", "symlink", "fifo"])
def test_a_path_that_is_not_a_result_is_refused_unless_overwrite(tmp_path, kind):
    path, target = tmp_path / "run.h5", tmp_path / "precious.txt"
    target.write_text("precious")
    if kind == "text":
        path.write_text("precious")
    elif kind == "symlink":
        path.symlink_to(target)
    else:
        os.mkfifo(path)
    load = Counting()
    expect(softloco.OutputError, lambda: run(path, load), "output = ", "overwrite=True")
    assert load.calls == 0 and target.read_text() == "precious"
    assert run(path, overwrite=True).status == "completed"
    assert not path.is_symlink() and softloco.load_result(path).status == "completed"
    assert target.read_text() == "precious"


def test_a_directory_is_refused_even_with_overwrite(tmp_path):
    expect(softloco.OutputError, lambda: run(tmp_path, overwrite=True), "output = ", "directory")


def test_a_result_file_is_replaced_and_overwrite_must_be_a_bool(tmp_path):
    path = tmp_path / "run.h5"
    run(path)
    assert run(path).status == "completed"
    expect(softloco.OutputError, lambda: run(path, overwrite="yes"), "overwrite = 'yes'")
    expect(softloco.SoftlocoError, lambda: run(path, resume="no"), "resume = 'no'")
    expect(softloco.OutputError, lambda: run(tmp_path / "none.h5", resume=True),
           "no result file to resume from")


def test_save_refuses_to_replace_another_file(tmp_path):
    trajectory = run(None)
    other = tmp_path / "notes.txt"
    other.write_text("notes")
    expect(softloco.OutputError, lambda: trajectory.save(other), "path = ", "overwrite=True")
    assert other.read_text() == "notes"
    trajectory.save(other, overwrite=True)
    assert softloco.load_result(other).status == "completed"


def test_a_failed_write_keeps_the_result_and_leaves_no_temporary_file(tmp_path, monkeypatch):
    """Writing fails (a full disk): the completed trajectory comes with the OutputError; a run
    stopped by a load keeps its own error, the trajectory and a note of the failed write."""
    reference = run(None)

    def full_disk(f, trajectory):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(softloco.io.results, "_write_trajectory", full_disk)
    path = tmp_path / "run.h5"
    with pytest.raises(softloco.OutputError, match="No space left") as info:
        run(path)
    assert "output = " in str(info.value)
    assert np.array_equal(info.value.trajectory.q, reference.q)
    with pytest.raises(RuntimeError, match="boom") as info:
        run(path, Counting(fail_at=30))
    assert len(info.value.trajectory) > 0
    assert any("No space left" in note for note in info.value.__notes__)
    assert leftovers(tmp_path) == [] and not path.exists()


def test_stale_temporary_files_are_removed(tmp_path):
    path = tmp_path / "run.h5"
    stale = tmp_path / ".run.h5.99999999.0123abcd.tmp"     # no such process
    stale.write_bytes(b"half written")
    kept = tmp_path / ".other.h5.99999999.0123abcd.tmp"
    kept.write_bytes(b"not ours")
    run(path)
    assert not stale.exists() and kept.exists()
    with h5py.File(path) as f:
        assert f.attrs["format"].decode() == "softloco-result"
