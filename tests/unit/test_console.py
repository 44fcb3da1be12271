"""The documented commands print no warning: each runs as a user would run it, in a subprocess
(shortened where a full run would take minutes), and its stderr is checked for the word
'Warning' (Numba's performance advice, Matplotlib's, NumPy's, Python's own all say it).

The commands are those of the README and docs/: the two applications (with their figures and
animation), their model files, 'softloco check', '--help' and '--version'. The kernels they use
are the test suite's own, so they are usually cached; on a cold cache this test compiles them.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

COMMANDS = {
    "version": ["--version"],
    "help": ["run", "mav-hovering", "--help"],
    "mav-hovering": ["run", "mav-hovering", "--cycles", "0.1"],
    "dead-fish-kvs": ["run", "dead-fish-kvs", "--periods", "0.02", "--segments", "10"],
    "check mav-hovering.toml": ["check", "mav-hovering.toml"],
    "run mav-hovering.toml": ["run", "mav-hovering.toml", "--duration", "0.004"],
}


def run_command(arguments, folder):
    """(exit code, stdout, stderr) of ``softloco ARGUMENTS`` run in ``folder``, in a fresh
    interpreter with the default warning filters."""
    environment = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    environment.pop("PYTHONWARNINGS", None)
    done = subprocess.run(
        [sys.executable, "-c", "import sys; from softloco.cli import main; sys.exit(main())",
         *arguments], cwd=folder, env=environment, capture_output=True, text=True, timeout=1800)
    return done.returncode, done.stdout, done.stderr


@pytest.mark.parametrize("name", COMMANDS)
def test_documented_command_prints_no_warning(name, tmp_path):
    code, out, err = run_command([*COMMANDS[name], *(["--out", str(tmp_path / "out")]
                                                      if COMMANDS[name][0] == "run"
                                                      and "--help" not in COMMANDS[name]
                                                      else [])], tmp_path)
    assert code == 0, err
    assert "Warning" not in err and "warning" not in err.lower(), err
    assert "Traceback" not in err, err
    if name == "version":
        assert out.startswith("softloco ")


def test_the_checker_sees_a_warning(tmp_path):
    """The same check fails on a command that warns (a deliberate NumbaPerformanceWarning is
    not filtered when it comes from outside softloco's sources)."""
    script = tmp_path / "warn.py"
    script.write_text("import warnings\nimport softloco\n"
                      "from numba.core.errors import NumbaPerformanceWarning\n"
                      "warnings.warn('@ is faster on contiguous arrays', NumbaPerformanceWarning)\n")
    environment = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    done = subprocess.run([sys.executable, str(script)], env=environment, capture_output=True,
                          text=True, timeout=300)
    assert "Warning" in done.stderr
