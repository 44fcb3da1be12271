"""The one-line notice of a first compilation (softloco._compile_notice): printed when, and
only when, one of softloco's compiled functions compiles; on a terminal, with its progress."""

import io
import time

import numba
import pytest

from softloco import _compile_notice
from softloco._compile_notice import MESSAGE


def _compiled(module):
    """A fresh (never compiled, never cached) Numba function that claims to live in
    ``module``."""
    def add_one(x):
        return x + 1
    add_one.__module__ = module
    return numba.njit(add_one)


class _Terminal(io.StringIO):
    def isatty(self):
        return True


@pytest.fixture
def notice_on(request):
    notices = []

    def install(stream, live=None):
        notice = _compile_notice.install(stream, live)
        notices.append(notice)
        return notice
    yield install
    for notice in notices:
        _compile_notice.uninstall(notice)


def test_one_line_when_softloco_compiles_and_none_for_others(notice_on):
    stream = io.StringIO()
    notice = notice_on(stream)
    _compiled("user_script")(1)
    assert stream.getvalue() == ""
    _compiled("softloco.probe")(1)
    _compiled("softloco.probe")(2.0)
    _compile_notice.uninstall(notice)
    assert stream.getvalue() == MESSAGE + "\n"           # one line, however many kernels
    assert notice.compiled == 2 and notice.seconds > 0.0


def test_nothing_when_nothing_compiles(notice_on):
    function = _compiled("softloco.probe")
    function(1)
    stream = io.StringIO()
    notice = notice_on(stream)
    function(3)                                           # already compiled for int64
    _compile_notice.uninstall(notice)
    assert stream.getvalue() == "" and notice.compiled == 0


def test_the_line_shows_progress_in_place_on_a_terminal(notice_on, monkeypatch):
    monkeypatch.setattr(_compile_notice, "TICK", 0.01)
    stream = _Terminal()
    notice = notice_on(stream)
    assert notice.live
    _compiled("softloco.probe")(1)
    time.sleep(0.1)
    _compile_notice.uninstall(notice)
    text = stream.getvalue()
    assert text.startswith(MESSAGE) and text.endswith("cached for the next runs\n")
    assert text.count("\n") == 1                          # one line, rewritten with \r
    assert f"\r{MESSAGE}: 1 kernels, " in text


def test_scripts_in_a_terminal_get_the_notice_and_the_command_line_replaces_it(monkeypatch):
    terminal = _Terminal()
    monkeypatch.setattr(_compile_notice.sys, "stderr", terminal)
    monkeypatch.setattr(_compile_notice, "DEFAULT", None)
    default = _compile_notice.install_default()
    assert default.installed and default.live and _compile_notice.install_default() is default
    command = _compile_notice.replace_default(io.StringIO())
    assert not default.installed and _compile_notice.DEFAULT is None and command.installed
    _compile_notice.uninstall(command)
    assert terminal.getvalue() == ""
