"""Every kind of mistake in a model file is a ModelError naming the file, the table, the key
and the value (with the nearest valid names for an unknown one, and the line of the key)."""

import pytest

from softloco.errors import ModelError
from softloco.io.modelfile import load_model_file, loads_model_file
from tests.unit.expect import expect

VALID = """\
format = "softloco-model 1"

[bodies.torso]
mass = 1.0
inertia = [0.01, 0.01, 0.01]

[bodies.arm]
parent = "torso"
joint = { kind = "RevoluteJoint", axis = [0, 0, 1] }
placement = { translation = [0.1, 0, 0] }
mass = 0.2
inertia = [1e-4, 1e-3, 1e-3]

[beams.tail]
parent = "torso"
length = 0.2
section = { kind = "CircularSection", radius = 0.01 }
density = 1000.0
young_modulus = 1e6
shear_modulus = 3e5
discretization = { kind = "GeometricallyExact", segments = 3 }

[flows.current]
kind = "UniformFlow"
velocity = [0.1, 0.0, 0.0]

[[loads]]
kind = "ResistiveDrag"
body = "tail"
flow = "current"

[motions]
arm = { kind = "Harmonic", amplitude = 0.1, frequency = 1.0 }

[initial_state]
q = { "tail.strain[0]" = [0.0, 0.0, 0.0, 0.0] }

[simulation]
duration = 0.1
method = "dopri5"
"""


def read(text):
    return loads_model_file(text, "robot.toml")


def changed(old, new):
    assert old in VALID, old
    return VALID.replace(old, new, 1)


def test_the_valid_file_reads():
    spec = read(VALID)
    assert spec.model.nb == 5 and spec.duration == 0.1 and len(spec.loads) == 1
    assert list(read(changed("arm = { kind", '"arm[0]" = { kind')).motions) == ["arm[0]"]


CASES = {
    "syntax": ("mass = 0.2", "mass = 0.2 kg", ["robot.toml", "not valid TOML", "line 11"]),
    "unknown top-level table": ("[simulation]", "[simulaton]",
                                ["simulaton", "unknown key of the file's top level",
                                 "did you mean 'simulation'"]),
    "unknown key": ("mass = 0.2", "mas = 0.2",
                    ["robot.toml: [bodies.arm] mas = 0.2", "did you mean 'mass'", "line 11"]),
    "wrong type": ("mass = 0.2", 'mass = "heavy"',
                   ["[bodies.arm] mass = 'heavy': must be a number", "line 11"]),
    "ragged matrix": ("inertia = [1e-4, 1e-3, 1e-3]", "inertia = [[1e-4, 0, 0], [0, 1e-3]]",
                      ["[bodies.arm] inertia = [[0.0001, 0, 0], [0, 0.001]]", "3 x 3"]),
    "wrong type of vector": ("inertia = [1e-4, 1e-3, 1e-3]", "inertia = [1e-4, 1e-3]",
                             ["[bodies.arm] inertia = [0.0001, 0.001]", "3 numbers"]),
    "negative mass": ("mass = 0.2", "mass = -0.2", ["[bodies.arm]: mass = -0.2", "line 11"]),
    "negative size": ("length = 0.2", "length = -0.2",
                      ["[beams.tail]: length = -0.2", "must be", "line 16"]),
    "negative radius": ("radius = 0.01", "radius = -0.01",
                        ["[beams.tail]", "half_width = -0.01", "must be finite and > 0"]),
    "missing key": ("density = 1000.0\n", "",
                    ["[beams.tail] density = None: is required"]),
    "unknown kind": ('kind = "RevoluteJoint"', 'kind = "Revolute"',
                     ["[bodies.arm] joint.kind = 'Revolute'", "did you mean 'RevoluteJoint'"]),
    "unknown parameter": ("axis = [0, 0, 1]", "axes = [0, 0, 1]",
                          ["[bodies.arm] joint.axes", "not a parameter of RevoluteJoint",
                           "did you mean 'axis'"]),
    "bad joint axis": ("axis = [0, 0, 1]", "axis = [0, 0, 0]",
                       ["[bodies.arm] joint", "axis = [0.0, 0.0, 0.0]", "non-zero"]),
    "missing parent": ('parent = "torso"\njoint', 'parent = "torsoo"\njoint',
                       ["[bodies.arm] parent = 'torsoo'", "no body, beam, frame or link",
                        "did you mean 'torso'"]),
    "missing joint": ('joint = { kind = "RevoluteJoint", axis = [0, 0, 1] }\n', "",
                      ["[bodies.arm] joint = None: is required"]),
    "two bases": ('parent = "torso"\nlength', "length",
                  ["bodies = ['bodies.torso', 'beams.tail']", "exactly one"]),
    "a joint on the base": ("[bodies.torso]\n", '[bodies.torso]\njoint = { kind = "FixedJoint" }\n',
                            ["[bodies.torso] joint", "the base has no joint"]),
    "urdf that does not exist": ('format = "softloco-model 1"\n',
                                 'format = "softloco-model 1"\n[model]\nurdf = "nope.urdf"\n',
                                 ["[model] urdf = 'nope.urdf': no such file"]),
    "law on a joint that does not exist": ("arm = { kind", "arn = { kind",
                                           ["[motions] arn", "must name a joint with degrees"
                                            " of freedom", "did you mean 'arm'"]),
    "law on a coordinate that does not exist": ("arm = { kind", '"arm[1]" = { kind',
                                                ["[motions]", "'arm[1]'",
                                                 "joint 'arm' has coordinates 0 to 0"]),
    "unknown law": ('kind = "Harmonic"', 'kind = "Harmonik"',
                    ["[motions] arm.kind = 'Harmonik'", "did you mean 'Harmonic'"]),
    "bad law parameter": ("frequency = 1.0", "frequency = 1.0, ramp = -1.0",
                          ["[motions] arm", "ramp = -1.0"]),
    "unknown flow": ('flow = "current"', 'flow = "currant"',
                     ["[loads[0]] flow = 'currant'", "no [flows.currant] table",
                      "did you mean 'current'"]),
    "load on a body that does not exist": ('body = "tail"', 'body = "tial"',
                                           ["[loads[0]] kind", "tial"]),
    "unknown load": ('kind = "ResistiveDrag"', 'kind = "Drag"',
                     ["[loads[0]] kind = 'Drag'", "unknown load", "ResistiveDrag"]),
    "rpy and rotation": ("placement = { translation = [0.1, 0, 0] }",
                         "placement = { rpy = [0, 0, 0], rotation = [[1, 0, 0], [0, 1, 0], "
                         "[0, 0, 1]] }",
                         ["[bodies.arm] placement.rotation", "rpy or rotation, not both"]),
    "not a rotation": ("placement = { translation = [0.1, 0, 0] }",
                       "placement = { rotation = [[1, 0, 0], [0, 2, 0], [0, 0, 1]] }",
                       ["[bodies.arm] placement.rotation", "must be a rotation matrix"]),
    "initial state of a joint that does not exist": ('q = { "tail.strain[0]"', 'q = { "tail.strain[9]"',
                                                     ["[initial_state] q.tail.strain[9]",
                                                      "did you mean", "'tail.strain[0]'"]),
    "initial state of the wrong size": ("[0.0, 0.0, 0.0, 0.0] }", "[0.0, 0.0] }",
                                        ["[initial_state] q.tail.strain[0] = [0.0, 0.0]",
                                         "4 numbers"]),
    "no simulation": ("[simulation]\nduration = 0.1\nmethod = \"dopri5\"\n", "",
                      ["robot.toml: simulation = None: is required (a [simulation] table"]),
    "negative duration": ("duration = 0.1", "duration = -0.1",
                          ["[simulation] duration = -0.1: must be > 0", "line 39"]),
    "negative tolerance": ('method = "dopri5"', 'method = "dopri5"\natol = [1e-8, -1e-8]',
                           ["[simulation] atol = [1e-08, -1e-08]: must be > 0", "line 41"]),
    "unknown method": ('method = "dopri5"', 'method = "dopri"',
                       ["[simulation] method = 'dopri'", "must be one of",
                        "did you mean 'dopri5'"]),
    "wrong format": ('format = "softloco-model 1"', 'format = "softloco-model 2"',
                     ["format = 'softloco-model 2'", "must be one of ['softloco-model 1']"]),
}

#: a motion controller of the torso's altitude through the arm's Harmonic, before the arm's law
CONTROLLER = ('torso = { kind = "WingbeatControl", kp = [0, 0, 1.0, 0, 0, 0], kd = 0.1, '
              'joints = { arm = [[0, 0, 1, 0, 0, 0], [0, 0, 0, 0.5, 0, 0]] } }\n')


def _controller_mistake(old, new, fragments):
    """A case of :data:`CASES`: the controller, with ``old`` replaced by ``new``, added to
    [motions]."""
    assert old in CONTROLLER, old
    return "[motions]\n", "[motions]\n" + CONTROLLER.replace(old, new, 1), fragments


CASES |= {f"controller: {name}": _controller_mistake(*case) for name, case in {
    "gain that is not a number": ("kp = [0, 0, 1.0, 0, 0, 0]", 'kp = "high"',
                                  ["[motions] torso", "kp = 'high'", "must be a number"]),
    "joint that does not exist": ("joints = { arm", "joints = { arn",
                                  ["[motions] torso", "joints = 'arn'", "did you mean 'arm'"]),
    "joint without a Harmonic": ("joints = { arm", 'joints = { "tail.strain[0]"',
                                 ["[motions] torso", "joints = 'tail.strain[0]'",
                                  "imposed by a Harmonic of its own"]),
    "weights of the wrong shape": ("[0, 0, 0, 0.5, 0, 0]] }", "[0, 0, 0, 0.5, 0]] }",
                                   ["[motions] torso", "joints['arm']", "shape (2, 6)"]),
    "negative bandwidth": ("kd = 0.1,", "kd = 0.1, bandwidth = -1.0,",
                           ["[motions] torso", "bandwidth = -1.0", "> 0", "line 33"]),
    "bad law in the target": ("kd = 0.1,", 'kd = 0.1, target_position = [0, 0, { kind = '
                              '"Harmonik" }],', ["[motions] torso.target_position[2].kind",
                                                 "did you mean 'Harmonic'"]),
    "not a rotation in the target": ("kd = 0.1,", "kd = 0.1, target_pose = { rotation = "
                                     "[[1, 0, 0], [0, 2, 0], [0, 0, 1]] },",
                                     ["[motions] torso.target_pose.rotation",
                                      "must be a rotation matrix"]),
    "on a body that is not the base": ("torso = { kind", "tail = { kind",
                                       ["[motions] tail", "motions = 'tail'",
                                        "a motion controller (WingbeatControl) is keyed by "
                                        "the reference body 'torso'"]),
}.items()}


@pytest.mark.parametrize("case", sorted(CASES))
def test_each_mistake_names_file_table_key_and_value(case):
    old, new, fragments = CASES[case]
    message = expect(ModelError, lambda: read(changed(old, new)), *fragments)
    assert message.startswith("robot.toml"), message


def test_a_file_that_does_not_exist(tmp_path):
    expect(ModelError, lambda: load_model_file(tmp_path / "robot.toml"), "robot.toml",
           "cannot be read")


def test_the_line_is_that_of_the_key_in_its_table():
    message = expect(ModelError, lambda: read(changed('mass = 0.2', 'mass = "x"')), "line 11")
    lines = VALID.splitlines()
    assert lines[10].startswith("mass = 0.2"), message


#: VALID's tail on the link "tool" of the URDF arm
URDF = ('[model]\nurdf = "robot.urdf"\n\n'
        + VALID[VALID.index("[beams.tail]"):VALID.index("[flows.current]")].replace(
            'parent = "torso"', 'parent = "tool"')
        + "[simulation]\nduration = 0.1\n")


@pytest.fixture
def urdf_folder(tmp_path):
    from tests.consistency.test_urdf_composition import ARM

    (tmp_path / "robot.urdf").write_text(ARM.read_text())
    return tmp_path


def read_in(folder, text):
    (folder / "robot.toml").write_text(text)
    return load_model_file(folder / "robot.toml")


def test_a_beam_on_a_urdf_link(urdf_folder):
    model = read_in(urdf_folder, URDF).model
    assert model.body_names[:4] == ("base", "upper_arm", "forearm", "slider")
    assert "tail[0]" in model.body_names and "tool" in model.frames


def test_a_missing_urdf_link_names_the_links_near_it(urdf_folder):
    expect(ModelError, lambda: read_in(urdf_folder, URDF.replace('"tool"', '"tools"')),
           "robot.toml: [beams.tail] parent = 'tools'", "did you mean 'tool'")


def test_a_base_next_to_a_urdf_is_refused(urdf_folder):
    expect(ModelError, lambda: read_in(urdf_folder, URDF.replace('parent = "tool"\n', "")),
           "[beams.tail] parent = None: is required: the URDF's root link is the base")


def test_a_bad_urdf_is_named(urdf_folder):
    (urdf_folder / "robot.urdf").write_text("<robot><link name='a'>")
    expect(ModelError, lambda: read_in(urdf_folder, URDF), "robot.toml: [model] urdf:",
           "robot.urdf", "not valid XML", "(line 2)")


def test_the_line_of_a_key_in_a_sub_table():
    from softloco.scenarios.files import scenario_file

    text = scenario_file("dead-fish-kvs").read_text().replace("peak = 18e-3", "peak = -18e-3")
    line = next(k for k, row in enumerate(text.splitlines(), 1) if "peak = -18e-3" in row)
    expect(ModelError, lambda: loads_model_file(text, "fish.toml"), "[beams.fish]",
           "peak = -0.018", f"(line {line})")
