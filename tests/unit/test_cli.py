"""The command line: bad numbers and paths are refused before anything runs, with exit code 2
and one line ``softloco: error: <field> = <value>: <requirement>``; metrics are strict JSON."""

import json
import re

import numpy as np
import pytest

from softloco.cli import main, strict_json

LINE = re.compile(r"softloco: error: (--[a-z-]+) = (.+): (.+)")


@pytest.mark.parametrize("argv, option", [
    (["demo", "--duration", "nan"], "--duration"),
    (["demo", "--duration", "inf"], "--duration"),
    (["demo", "--dt=-1e-3"], "--dt"),
    (["demo", "--duration", "1e300"], "--duration"),
    (["run", "mav-hovering", "--cycles", "nan"], "--cycles"),
    (["run", "mav-hovering", "--rtol", "inf"], "--rtol"),
    (["run", "mav-hovering", "--segments", "0"], "--segments"),
    (["run", "mav-hovering", "--duration=-inf"], "--duration"),
    (["run", "dead-fish-kvs", "--gauss-points", "100000"], "--gauss-points"),
    (["run", "dead-fish-kvs", "--core-radius", "nan"], "--core-radius"),
    (["run", "dead-fish-kvs", "--phase", "inf"], "--phase"),
    (["run", "dead-fish-kvs", "--atol", "0"], "--atol"),
    (["run", "continuum-snake", "--periods", "nan"], "--periods"),
    (["run", "continuum-snake", "--dt", "0"], "--dt"),
])
def test_bad_numbers_exit_2_with_one_line(capsys, argv, option):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    match = LINE.fullmatch(err.strip())
    assert match and match.group(1) == option, err


def test_out_naming_a_file_is_refused_before_the_run(capsys, tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("keep")
    assert main(["demo", "--out", str(afile)]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and LINE.fullmatch(captured.err.strip()).group(1) == "--out"
    assert afile.read_text() == "keep"


def test_metrics_are_strict_json():
    metrics = {"drift": np.float64(np.nan), "lift": np.float32(1.5), "peak": [np.inf, 2.0],
               "steps": np.int64(3), "status": "diverged", "nested": {"x": -np.inf}}
    text = json.dumps(strict_json(metrics), allow_nan=False)
    assert json.loads(text) == {"drift": None, "lift": 1.5, "peak": [None, 2.0], "steps": 3,
                                "status": "diverged", "nested": {"x": None}}


def test_argparse_errors_are_one_line_too(capsys):
    with pytest.raises(SystemExit) as info:
        main(["demo", "--duration", "abc"])
    err = capsys.readouterr().err
    assert info.value.code == 2 and err.count("\n") == 1
    assert err.startswith("softloco: error: argument --duration")


def test_version(capsys):
    import softloco

    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    assert capsys.readouterr().out.strip() == f"softloco {softloco.__version__}"


def test_first_compilation_is_announced_in_one_line(monkeypatch):
    """The command installs the compile notice on stderr (its behaviour:
    tests/unit/test_compile_notice.py) and removes it when done."""
    import io

    import softloco.cli as cli
    from softloco import _compile_notice

    stream = io.StringIO()
    monkeypatch.setattr(cli.sys, "stderr", stream)
    notice = cli.announce_first_compilation()
    assert notice.installed and notice.stream is stream and not notice.live
    _compile_notice.uninstall(notice)
    assert not notice.installed and stream.getvalue() == ""
