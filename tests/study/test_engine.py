"""The study engine on a real LocalCluster of 2 workers: results equal to serial runs bit for
bit, a worker killed mid-study, a failing case, interrupt and resume."""

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from softloco.io.modelfile import loads_model_file
from softloco.io.results import load_result
from softloco.study import run_study
from softloco.study.records import read_summary
from tests.study.conftest import GRID, PENDULUM, write_study

ARRAYS = ("time", "base_pose", "base_twist", "q", "dq", "kinetic_energy")


def serial_trajectory(angle, mass, duration):
    """The case run by hand: the model file's text edited, read and simulated here."""
    text = (PENDULUM.replace("q = { arm = 0.3 }", f"q = {{ arm = {angle!r} }}")
            .replace("mass = 0.1\n", f"mass = {mass!r}\n")
            .replace("duration = 0.5", f"duration = {duration!r}"))
    return loads_model_file(text).simulate()


def test_cluster_results_equal_serial_runs_bit_for_bit(tmp_path, cluster):
    study = write_study(tmp_path, GRID.format(duration=0.5))
    result = run_study(study, out=tmp_path / "out", client=cluster.client, progress=False,
                       figures=False)
    assert result.count("done") == 8 and result.run == 8
    workers = {record["worker"] for record in result.records.values()}
    assert len(workers) == 2                # both workers ran cases
    for record in result.records.values():
        values = record["values"]
        mine = serial_trajectory(values["angle"], values["mass"], 0.5)
        theirs = load_result(tmp_path / "out" / "cases" / f"{record['id']}.h5", model=False)
        for name in ARRAYS:
            assert np.array_equal(getattr(mine, name), getattr(theirs, name)), name
        assert record["metrics"]["max_kinetic_energy_J"] == float(mine.kinetic_energy.max())
    again = run_study(study, out=tmp_path / "out", client=cluster.client, progress=False,
                      figures=False)
    assert again.run == 0 and again.count("done") == 8     # finished cases are skipped


def test_a_killed_worker_loses_no_case(tmp_path, cluster):
    study = write_study(tmp_path, GRID.format(duration=120.0))     # about 0.6 s a case
    out = tmp_path / "out"
    outcome = {}
    thread = threading.Thread(target=lambda: outcome.update(result=run_study(
        study, out=out, client=cluster.client, progress=False, figures=False)))
    thread.start()
    pids = cluster.client.run(os.getpid)
    victim, running = None, []
    deadline = time.monotonic() + 120
    while victim is None and time.monotonic() < deadline:
        records = list((out / "cases").glob("*.json")) if (out / "cases").exists() else []
        busy = {address: keys for address, keys in cluster.client.processing().items()
                if any("case-" in str(key) for key in keys)}
        if busy and records:              # mid-study: a case finished, another running
            address, keys = next(iter(busy.items()))
            victim = pids[address]
            os.kill(victim, signal.SIGKILL)
            running = [str(key).split("-")[2] for key in keys]
        time.sleep(0.05)
    thread.join(timeout=300)
    assert victim is not None and not thread.is_alive()
    rows = read_summary(out / "summary.csv")
    assert sorted(row["id"] for row in rows) == [f"case-{k:04d}" for k in range(8)]
    assert all(row["status"] == "done" for row in rows)
    retried = [row for row in rows if f"case-{running[0]}" == row["id"]] if running else []
    assert retried and not str(retried[0]["worker"]).endswith(f":{victim}")


FAILING = GRID.replace('kind = "grid"', 'kind = "list"\n' + "\n".join(
    f'[[design.cases]]\nlabel = "{label}"\nmass = {mass}\n'
    for label, mass in (("light", 0.1), ("negative", -1.0), ("heavy", 0.2), ("lighter", 0.05))))


def test_a_raising_case_is_recorded_failed_and_the_others_complete(tmp_path, cluster):
    study = write_study(tmp_path, FAILING.format(duration=0.2))
    result = run_study(study, out=tmp_path / "out", client=cluster.client, progress=False,
                       figures=False)
    failed = [r for r in result.records.values() if r["status"] == "failed"]
    assert [r["label"] for r in failed] == ["negative"]
    assert "mass" in failed[0]["error"] and "Traceback" in failed[0]["traceback"]
    assert result.count("done") == 3
    record = json.loads((tmp_path / "out" / "cases" / f"{failed[0]['id']}.json").read_text())
    assert record["status"] == "failed"
    again = run_study(study, out=tmp_path / "out", client=cluster.client, progress=False,
                      figures=False, rerun_failed=True)
    assert again.run == 1 and again.records[failed[0]["id"]]["attempts"] == 2


def _command(study, out):
    # Ctrl-C as at a terminal: a suite started in the background of a non-interactive shell
    # passes SIGINT on ignored, and the study would rightly ignore it too
    code = ("import signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "
            "from softloco.cli import main; sys.exit(main())")
    return [sys.executable, "-c", code, "study", str(study), "--out", str(out), "--workers",
            "2", "--no-plots", "--no-progress"]


def test_interrupt_stops_cleanly_and_the_study_resumes(tmp_path, cluster):
    study = write_study(tmp_path, GRID.format(duration=60.0))      # about 0.2 s a case
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[2] / "src")}
    process = subprocess.Popen(_command(study, out), env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    # the first cases wait for the client and the workers to load (or, on a cold cache,
    # compile) the kernels: minutes on a loaded 2-core machine
    deadline, sent = time.monotonic() + 900, False
    while time.monotonic() < deadline and process.poll() is None:
        if len(list((out / "cases").glob("*.json"))) >= 2 if (out / "cases").exists() else 0:
            process.send_signal(signal.SIGINT)
            sent = True
            break
        time.sleep(0.05)
    stdout, stderr = process.communicate(timeout=300)
    assert sent, f"no interrupt sent: the study ended first ({process.returncode}): {stdout}"
    assert process.returncode == 130, stderr
    assert "interrupted" in stderr and "Traceback" not in stderr
    assert "distributed" not in stderr and "Warning" not in stderr     # our output only
    before = {path.stem: json.loads(path.read_text()) for path in (out / "cases").glob("*.json")}
    assert 2 <= len(before) < 8
    result = run_study(study, out=out, client=cluster.client, progress=False, figures=False)
    assert result.count("done") == 8 and result.run == 8 - len(before)
    assert all(result.records[k]["attempts"] == 1 for k in result.records)
    rows = read_summary(out / "summary.csv")
    assert len(rows) == 8 and len({row["id"] for row in rows}) == 8


@pytest.mark.parametrize("workers", [0])
def test_the_command_refuses_a_bad_worker_count(tmp_path, workers, capsys):
    from softloco.cli import main

    study = write_study(tmp_path, GRID.format(duration=0.1))
    assert main(["study", str(study), "--workers", str(workers)]) == 2
    assert "--workers = 0" in capsys.readouterr().err


def test_a_study_runs_on_an_existing_scheduler_by_its_address(tmp_path, cluster):
    study = write_study(tmp_path, GRID.format(duration=0.1).replace(
        "values = [0.1, 0.2, 0.3, 0.4]", "values = [0.1]"))
    result = run_study(study, out=tmp_path / "out", progress=False, figures=False,
                       scheduler=cluster.cluster.scheduler_address)
    assert result.count("done") == 2 and cluster.count() == 2     # the cluster is still up


def _cache_folder():
    """The worker's NUMBA_CACHE_DIR (read there: ``os.environ.get`` would pickle the
    client's environment)."""
    return os.environ.get("NUMBA_CACHE_DIR")


def test_the_cache_folder_reaches_the_local_workers(tmp_path):
    from softloco.study.engine import Cluster

    with Cluster(workers=1, cache_dir=tmp_path / "kernels") as started:
        seen = started.client.run(_cache_folder)
    assert list(seen.values()) == [str(tmp_path / "kernels")]
