"""The LLVM optimisation level of softloco's compiled functions, and of theirs only.

Numba optimises every compiled function's module, and again the module of every caller that
links it (see ``docs/design.md``, "Compilation time"), at the level of ``numba.config.OPT``
(``NUMBA_OPT``, 3 by default). softloco's kernels compile at :data:`LEVEL` instead: while one
of softloco's functions compiles, :class:`ScopedLevel` sets ``numba.config.OPT`` to it, and puts
back the level that was there when the compilation ends; a function of someone else's that
compiles in between (a user's ``@njit`` function called from a kernel) gets that level too,
so the user's own code compiles as Numba's settings say.

The switch follows Numba's compile events (``numba.core.event``), which nest exactly as the
compilations do and are sent under Numba's compiler lock (one compilation at a time). The
level changes the optimisation passes only (``numba.core.codegen`` reads ``config.OPT`` each
time it builds them); the machine-code generator keeps Numba's level.
"""

from numba.core import config, event

from softloco._compile_notice import is_ours

#: LLVM optimisation level of softloco's compiled functions (0-3)
LEVEL = 1


class ScopedLevel(event.Listener):
    """Listener of ``numba:compile`` events: softloco's functions compile at ``level``, every
    other function at the level set when the outermost compilation started."""

    def __init__(self, level):
        self.level = level
        self._saved = []

    def on_start(self, ev):
        outer = self._saved[0] if self._saved else config.OPT
        self._saved.append(config.OPT)
        config.OPT = config._OptLevel(self.level) if is_ours(ev) else outer

    def on_end(self, ev):
        config.OPT = self._saved.pop()


def install(level=LEVEL):
    """Register a :class:`ScopedLevel` at ``level`` and return it."""
    listener = ScopedLevel(level)
    event.register("numba:compile", listener)
    return listener


#: the listener installed at import
INSTALLED = install()
