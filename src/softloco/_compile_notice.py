"""One line on the console while Numba compiles softloco's kernels.

The first run after an install or an upgrade compiles the kernels a command needs (later runs
load them from Numba's on-disk cache, see :mod:`softloco._numba_cache`). :func:`install` makes
that wait visible: when the first of softloco's compiled functions starts compiling, one line
says so on ``stream`` ("softloco: compiling the kernels, first run only"); on a terminal the
same line then shows, in place, how many kernels are done and the seconds spent, and ends when
the compilation does. Runs whose kernels all come from the cache print nothing.

The line is driven by Numba's compile events (``numba.core.event``), so it appears exactly when
something compiles, whatever the command or script. The command line installs it for every
command; ``import softloco`` installs it for scripts run in a terminal (stderr a TTY), so that a
script on a new code path does not sit silent either.
"""

import sys
import threading
import time

from numba.core import event

#: seconds between two updates of the line on a terminal
TICK = 0.5
MESSAGE = "softloco: compiling the kernels, first run only"


def is_ours(ev):
    """Whether the compile event ``ev`` is of one of softloco's functions."""
    dispatcher = ev.data.get("dispatcher") if isinstance(ev.data, dict) else None
    module = getattr(getattr(dispatcher, "py_func", None), "__module__", "") or ""
    return module == "softloco" or module.startswith("softloco.")


class CompileNotice(event.Listener):
    """Listener of ``numba:compile`` events printing the line (see the module's docstring).

    ``stream`` is where it writes (a file object); ``live`` whether the line is rewritten in
    place with the progress (default: when ``stream`` is a terminal). ``compiled`` counts the
    functions compiled, ``seconds`` the wall time of the outermost compilations.
    """

    def __init__(self, stream=None, live=None):
        self.stream = sys.stderr if stream is None else stream
        self.live = _is_terminal(self.stream) if live is None else bool(live)
        self.compiled, self.seconds = 0, 0.0
        self._depth, self._since, self._announced, self._ended = 0, None, False, False
        self._lock = threading.Lock()
        self._ticker = None
        self.installed = False

    def on_start(self, ev):
        if not is_ours(ev):
            return
        with self._lock:
            self._depth += 1
            if self._depth > 1:
                return
            self._since = time.perf_counter()
            if not self._announced:
                self._announced = True
                self._write(MESSAGE if self.live else MESSAGE + "\n")
                if self.live:
                    self._ticker = threading.Thread(target=self._tick, daemon=True)
                    self._ticker.start()

    def on_end(self, ev):
        if not is_ours(ev):
            return
        with self._lock:
            self.compiled += 1
            self._depth -= 1
            if self._depth == 0 and self._since is not None:
                self.seconds += time.perf_counter() - self._since
                self._since = None

    def finish(self):
        """End the line on a terminal (the command is done): its last progress, a newline."""
        with self._lock:
            if self.live and self._announced and not self._ended:
                self._ended = True
                self._write(f"\r{self._progress()}, cached for the next runs\n")

    def _elapsed(self):
        running = 0.0 if self._since is None else time.perf_counter() - self._since
        return self.seconds + running

    def _progress(self):
        return f"{MESSAGE}: {self.compiled} kernels, {self._elapsed():.0f} s"

    def _tick(self):
        while True:
            time.sleep(TICK)
            with self._lock:
                if self._ended:
                    return
                if self._since is not None:
                    self._write(f"\r{self._progress()}")

    def _write(self, text):
        try:
            self.stream.write(text)
            self.stream.flush()
        except (OSError, ValueError):       # a closed or broken console: stay quiet
            pass


def _is_terminal(stream):
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


def install(stream=None, live=None):
    """Register a :class:`CompileNotice` on Numba's compile events and return it (call
    ``finish()`` on it when the command ends)."""
    notice = CompileNotice(stream, live)
    event.register("numba:compile", notice)
    notice.installed = True
    return notice


#: the notice ``import softloco`` installed for a script in a terminal, or None
DEFAULT = None


def install_default():
    """At import: install the notice when stderr is a terminal (once)."""
    global DEFAULT
    if DEFAULT is None and _is_terminal(sys.stderr):
        DEFAULT = install(sys.stderr, live=True)
    return DEFAULT


def replace_default(stream=None, live=None):
    """Uninstall the import-time notice, if any, and install one on ``stream`` (the command
    line's: one notice, not two)."""
    global DEFAULT
    if DEFAULT is not None:
        uninstall(DEFAULT, finish=False)
        DEFAULT = None
    return install(stream, live)


def uninstall(notice, finish=True):
    """Stop ``notice`` listening to the compile events (once uninstalled, nothing more);
    ``finish``: end its line first."""
    if finish:
        notice.finish()
    if notice.installed:
        notice.installed = False
        event.unregister("numba:compile", notice)
