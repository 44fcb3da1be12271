"""The README's model file: an eel driven by the paper's travelling curvature wave (eq. 5)
swims head first, slower than its wave.

Reference: anguilliform swimming (Lighthill's elongated-body theory, which the hydrodynamic load
implements): a wave travelling from head to tail pushes the body the other way, head first,
at a speed below the wave's, ``c = frequency x wavelength``; with no lateral asymmetry the
course stays straight.
"""

import re
from pathlib import Path

from softloco.io.modelfile import loads_model_file

README = Path(__file__).resolve().parents[2] / "README.md"


def test_the_readme_eel_swims_head_first_slower_than_its_wave():
    (block,) = re.findall(r"```toml\n(.*?)```", README.read_text(), re.S)
    spec = loads_model_file(block, "README.md")
    trajectory = spec.simulate(progress=False)
    assert trajectory.status == "completed"
    head = trajectory.base_pose[:, :3, 3]
    forward = -(head[-1, 0] - head[0, 0])          # the beam lies along +X from its head
    wave = spec.motions["eel"]
    wave_speed = wave.frequency * wave.wavelength
    duration = float(trajectory.time[-1])
    assert 0.05 < forward < wave_speed * duration, forward
    assert abs(head[-1, 1] - head[0, 1]) < 0.1 * forward
