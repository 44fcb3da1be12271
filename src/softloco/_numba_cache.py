"""Keep Numba's on-disk cache consistent with softloco's sources, and its performance advice
out of users' consoles.

Numba keys a cached function on the modification stamp of the file that defines it, not on the
functions it calls: after an edit of ``dynamics/kernels.py``, a cached integrator loop that
inlined the old kernel would still load. At import, softloco hashes its own sources and, when
the hash changed since the cache was written, deletes the package's cache files so that every
kernel is recompiled from the current code. Only the sources that import Numba count: editing a
scenario, a plot or the command line does not cost a recompilation.
"""

import hashlib
import re
import warnings
from pathlib import Path

import numba
from numba.core.errors import NumbaPerformanceWarning

# Numba advises, at compile time, that '@' is faster on contiguous arrays; softloco's kernels
# apply '@' to small strided views on purpose (a copy would cost more than it saves), and the
# advice is for their developers, not for users' consoles. Only warnings located in softloco's
# own sources are silenced.
warnings.filterwarnings("ignore", category=NumbaPerformanceWarning, module=r".*[/\\]softloco[/\\]")

_ROOT = Path(__file__).resolve().parent
_STAMP = _ROOT / "__pycache__" / "softloco-numba-sources.sha256"


#: a source that imports Numba (and so may define compiled functions); a source that only
#: mentions the word, in a docstring or a comment, does not count
_IMPORTS_NUMBA = re.compile(rb"^[ \t]*(?:import|from)[ \t]+numba\b", re.MULTILINE)


def sources_digest():
    """SHA-256 of the package's Python sources that import Numba (paths and contents)."""
    digest = hashlib.sha256()
    for path in sorted(_ROOT.rglob("*.py")):
        content = path.read_bytes()
        if _IMPORTS_NUMBA.search(content):
            digest.update(str(path.relative_to(_ROOT)).encode())
            digest.update(content)
    return digest.hexdigest()


@numba.njit(cache=True)
def opaque(flag):
    """``flag`` as a plain ``bool``. A compiled function given the literal ``True`` (a
    constant) compiles a specialisation for that value; given ``opaque(True)``, it uses the one
    it has for every boolean. Costs a call: for flags passed to large kernels, not in inner
    loops."""
    return bool(flag)


def refresh():
    """Delete stale Numba cache files of the package (best effort: a read-only install keeps
    its cache, which was then written by the same sources)."""
    try:
        current = sources_digest()
        if _STAMP.exists() and _STAMP.read_text() == current:
            return
        for pattern in ("*.nbi", "*.nbc"):
            for path in _ROOT.rglob(f"__pycache__/{pattern}"):
                path.unlink(missing_ok=True)
        _STAMP.parent.mkdir(exist_ok=True)
        _STAMP.write_text(current)
    except OSError:
        pass


refresh()
