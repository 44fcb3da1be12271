"""Compiling softloco's kernels prints nothing: Numba's performance advice about '@' on
strided arrays (which the modal kernels trigger on purpose) stays out of the console. Checked in
a fresh interpreter with an empty Numba cache, so the kernel really compiles."""

import os
import subprocess
import sys

SCRIPT = """
import numpy as np
import softloco
from softloco.dynamics.modal import section_motion
shapes = np.ones((2, 3, 4))[:, :, ::2]          # strided views, as the kernels pass them
h, J, J_dot_dr = section_motion(0.3, shapes[0], shapes[1], 2, np.ones(2), np.ones(2))
assert np.isfinite(J).all()
print("compiled")
"""


def test_compiling_a_kernel_prints_no_warning(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    done = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                          env=env, timeout=600, check=False)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "compiled"
    assert done.stderr == ""
