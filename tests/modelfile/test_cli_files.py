"""'softloco run FILE.toml' and 'softloco check FILE.toml': a bad file is one line naming the
file, the table and the key, exit code 2, no traceback and nothing written; a good one runs
with the scenarios' outputs, or is summarized."""

import json
import math
import re

import pytest

from softloco.cli import main
from softloco.io.results import load_result
from softloco.scenarios.files import scenario_file
from tests.modelfile.test_errors import VALID, changed

SHORT = VALID.replace("duration = 0.1", "duration = 0.02")


@pytest.mark.parametrize("command", ["run", "check"])
@pytest.mark.parametrize("text, fragment", [
    (changed("mass = 0.2", "mas = 0.2"), "[bodies.arm] mas = 0.2: unknown key"),
    (changed("mass = 0.2", "mass = 0.2 kg"), "not valid TOML"),
    (changed("arm = { kind", "arn = { kind"), "[motions] arn"),
    (None, "cannot be read"),
])
def test_a_bad_file_is_one_line_exit_2_and_nothing_written(tmp_path, capsys, command, text,
                                                           fragment):
    path = tmp_path / "robot.toml"
    if text is not None:
        path.write_text(text)
    out = tmp_path / "out"
    argv = [command, str(path)] + (["--out", str(out)] if command == "run" else [])
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "Traceback" not in captured.err
    assert captured.err.count("\n") == 1
    assert captured.err.startswith(f"softloco: error: {path}") and fragment in captured.err
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == (
        ["robot.toml"] if text is not None else [])


def test_run_writes_the_result_metrics_and_figure(tmp_path, capsys):
    path = tmp_path / "robot.toml"
    path.write_text(SHORT)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "robot.h5", "robot_metrics.json", "robot_overview.png"]
    metrics = json.loads((out / "robot_metrics.json").read_text())
    assert metrics["status"] == "completed" and metrics["duration_s"] == 0.02
    assert metrics["bodies"] == 5 and metrics["total_mass_kg"] == pytest.approx(
        1.0 + 0.2 + 1000.0 * math.pi * 0.01**2 * 0.2, rel=1e-12)
    assert load_result(out / "robot.h5").metadata["model_file"]["text"] == SHORT
    assert "written:" in capsys.readouterr().out


def test_check_prints_the_first_torsion_frequency_of_the_mav_wings(capsys):
    """The wings' first torsion mode, clamped: pi / (2 l) sqrt(G / rho) for a circular rod."""
    assert main(["check", str(scenario_file("mav-hovering"))]) == 0
    printed = capsys.readouterr().out
    line = next(line for line in printed.splitlines() if "frequencies" in line)
    values = [float(v) for v in re.findall(r"[\d.]+(?=,| Hz)", line)]
    expected = math.pi / (2 * 0.07) * math.sqrt(0.8e6 / 1400.0) / (2 * math.pi)
    assert values[:2] == [0.0, 0.0]        # the strokes: free revolute joints
    assert values[2] == pytest.approx(expected, rel=1e-3) and values[3] == values[2]  # 4 digits
    assert "bodies       5 (base 'body')" in printed and "4 (2 joint, 2 modal)" in printed
