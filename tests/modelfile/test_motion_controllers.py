"""Motion controllers in model files: a WingbeatControl keyed by the base body in [motions]
(its joints a table {joint: weights}, its target a placement and laws among numbers) is
checked with the laws it modulates, wherever it stands in the table (its mistakes:
tests/modelfile/test_errors.py)."""

import numpy as np

from softloco.integrate import BasePD, Harmonic, Tabulated, WingbeatControl
from tests.modelfile.test_errors import CONTROLLER, VALID, read

WITH_CONTROLLER = VALID.replace("[motions]\n", "[motions]\n" + CONTROLLER, 1)


def controlled(old, new):
    assert old in WITH_CONTROLLER, old
    return WITH_CONTROLLER.replace(old, new, 1)


def test_a_controller_before_the_laws_it_modulates_reads():
    spec = read(WITH_CONTROLLER)
    control = spec.motions["torso"]
    assert list(spec.motions) == ["torso", "arm"] and isinstance(control, WingbeatControl)
    np.testing.assert_array_equal(control.joints["arm"], [[0, 0, 1, 0, 0, 0],
                                                          [0, 0, 0, 0.5, 0, 0]])
    np.testing.assert_array_equal(control.kd, np.full(6, 0.1))
    assert control.target_position == (None, None, None)


def test_the_target_is_a_placement_and_laws_among_numbers():
    spec = read(controlled("kd = 0.1,", 'kd = 0.1, target_pose = { translation = [0, 0, 1], '
                           'rpy = [0.1, 0, 0] }, target_position = [0.2, 0, { kind = '
                           '"Tabulated", times = [0, 1], values = [0, 0.1] }],'))
    control = spec.motions["torso"]
    angle = 0.1
    np.testing.assert_allclose(control.target_pose[:3, :3],
                               [[1, 0, 0], [0, np.cos(angle), -np.sin(angle)],
                                [0, np.sin(angle), np.cos(angle)]], atol=1e-15)
    np.testing.assert_array_equal(control.target_pose[:3, 3], [0, 0, 1])
    x, y, z = control.target_position
    assert isinstance(x, Harmonic) and x.offset == 0.2 and x.amplitude == 0.0
    assert isinstance(y, Harmonic) and y.offset == 0.0
    assert isinstance(z, Tabulated)


def test_base_pd_joints_are_a_table_of_weights():
    text = VALID.replace('[motions]\narm = { kind = "Harmonic", amplitude = 0.1, frequency = 1.0 }',
                         '[torques]\ntorso = { kind = "BasePD", kp = 1.0, kd = 0.1, '
                         'joints = { arm = [0, 0, 0, 0, 0, -1] } }', 1)
    control = read(text).torques["torso"]
    assert isinstance(control, BasePD)
    np.testing.assert_array_equal(control.joints["arm"], [0, 0, 0, 0, 0, -1])


def test_none_in_a_law_array_leaves_that_entry_out():
    """TOML has no null: "none" in the target's array is Python's None (no law, no state), as
    the default (a climb on z alone)."""
    spec = read(controlled("kd = 0.1,", 'kd = 0.1, target_position = ["none", "none", { kind = '
                           '"Tabulated", times = [0, 1], values = [0, 0.1] }],'))
    x, y, z = spec.motions["torso"].target_position
    assert x is None and y is None and isinstance(z, Tabulated)
