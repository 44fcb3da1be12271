"""The URDF loader: structure, conventions, Pinocchio cross-check and error messages."""

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import softloco
from softloco.io.urdf import load_urdf, loads_urdf, rpy_to_matrix

pin = pytest.importorskip("pinocchio")

DATA = Path(__file__).resolve().parents[1] / "data"
ARM = DATA / "arm3.urdf"
QUADRUPED = DATA / "quadruped.urdf"
GRAVITY = np.array([0.3, -0.5, -9.81])

INERTIAL = """
    <inertial>
      <origin xyz="0.01 0.02 0.03" rpy="0.1 0.2 0.3"/>
      <mass value="{mass}"/>
      <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/>
    </inertial>"""


def link(name, mass=1.0, ixx=0.01, inertial=True):
    body = INERTIAL.format(mass=mass, ixx=ixx) if inertial else ""
    return f'  <link name="{name}">{body}\n  </link>\n'


def joint(name, parent, child, kind="revolute", xyz="0.1 0 0", rpy="0 0 0", axis="0 0 1"):
    axis_element = f'<axis xyz="{axis}"/>' if axis is not None else ""
    return (
        f'  <joint name="{name}" type="{kind}">\n'
        f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
        f'    <origin xyz="{xyz}" rpy="{rpy}"/>\n    {axis_element}\n  </joint>\n'
    )


def robot(*parts):
    return '<?xml version="1.0"?>\n<robot name="test">\n' + "".join(parts) + "</robot>\n"


def pose(xyz, rpy):
    g = np.eye(4)
    g[:3, :3] = rpy_to_matrix(rpy)
    g[:3, 3] = xyz
    return g


# --------------------------------------------------------------------------------------------
# Pinocchio cross-check
# --------------------------------------------------------------------------------------------


def pinocchio_model(path):
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    model.gravity = pin.Motion(GRAVITY, np.zeros(3))
    return model


def random_state(model, rng):
    base_pose = np.eye(4)
    base_pose[:3, :3] = Rotation.random(random_state=rng).as_matrix()
    base_pose[:3, 3] = rng.normal(size=3)
    return softloco.State(
        base_pose=base_pose, base_twist=rng.normal(size=6),
        q=rng.uniform(-1.5, 1.5, model.nv), dq=rng.normal(size=model.nv),
    )


def to_pinocchio(model, pmodel, state, tau):
    """Pinocchio (q, v, tau) of a softloco state; continuous joints take (cos, sin)."""
    q = np.zeros(pmodel.nq)
    v = np.zeros(pmodel.nv)
    tau_pin = np.zeros(pmodel.nv)
    q[:3] = state.base_pose[:3, 3]
    q[3:7] = Rotation.from_matrix(state.base_pose[:3, :3]).as_quat()  # x, y, z, w
    v[:6] = state.base_twist
    for j in range(2, pmodel.njoints):
        name = pmodel.names[j]
        s = model.joint_slice(name)
        iq, iv = pmodel.idx_qs[j], pmodel.idx_vs[j]
        assert pmodel.nvs[j] == 1
        if pmodel.nqs[j] == 1:
            q[iq] = state.q[s][0]
        else:
            q[iq:iq + 2] = np.cos(state.q[s][0]), np.sin(state.q[s][0])
        v[iv] = state.dq[s][0]
        tau_pin[iv] = tau[s][0]
    return q, v, tau_pin


def assert_close(actual, expected, rtol=1e-10):
    scale = max(1.0, np.abs(expected).max())
    assert np.abs(actual - expected).max() <= rtol * scale, (actual, expected)


@pytest.mark.parametrize(
    "path, merge_fixed", [(ARM, True), (QUADRUPED, True), (QUADRUPED, False)],
    ids=["arm3", "quadruped", "quadruped-unmerged"],
)
def test_matches_pinocchio(path, merge_fixed):
    model = load_urdf(path, gravity=GRAVITY, merge_fixed=merge_fixed)
    pmodel = pinocchio_model(path)
    data = pmodel.createData()
    assert model.total_mass == pytest.approx(sum(i.mass for i in pmodel.inertias), rel=1e-12)
    assert model.nv == pmodel.nv - 6
    assert sorted(model.joint_names) == sorted(pmodel.names[2:])
    rng = np.random.default_rng(7)
    for _ in range(10):
        state = random_state(model, rng)
        tau = rng.normal(size=model.nv)
        result = softloco.forward_dynamics(model, state, joint_torque=tau)
        q, v, tau_pin = to_pinocchio(model, pmodel, state, tau)
        ddq = pin.aba(pmodel, data, q, v, tau_pin)
        assert_close(result.base_acceleration, ddq[:6])
        for name in model.joint_names:
            j = pmodel.getJointId(name)
            assert_close(result.joint_acceleration[model.joint_slice(name)],
                         ddq[pmodel.idx_vs[j]:pmodel.idx_vs[j] + 1])


@pytest.mark.parametrize("path", [ARM, QUADRUPED], ids=["arm3", "quadruped"])
def test_merged_body_inertias_match_pinocchio(path):
    model = load_urdf(path)
    pmodel = pinocchio_model(path)
    for j in range(model.nb):
        pin_joint = 1 if j == 0 else pmodel.getJointId(model.descriptions[j].joint_name)
        np.testing.assert_allclose(model.body_inertia[j], pmodel.inertias[pin_joint].matrix(),
                                   rtol=0, atol=1e-13)
        placement = pmodel.jointPlacements[pin_joint].homogeneous
        np.testing.assert_allclose(model.joint_placement[j], placement, rtol=0, atol=1e-14)


@pytest.mark.parametrize("path", [ARM, QUADRUPED], ids=["arm3", "quadruped"])
def test_merged_frames_match_pinocchio(path):
    model = load_urdf(path)
    pmodel = pinocchio_model(path)
    for name, (body, placement) in model.frames.items():
        frame = pmodel.frames[pmodel.getFrameId(name, pin.BODY)]
        pin_joint = pmodel.getJointId(model.descriptions[body].joint_name) if body else 1
        assert frame.parentJoint == pin_joint
        np.testing.assert_allclose(placement, frame.placement.homogeneous, rtol=0, atol=1e-14)


# --------------------------------------------------------------------------------------------
# Structure and conventions
# --------------------------------------------------------------------------------------------


def test_arm_structure_and_merged_frames():
    model = load_urdf(ARM)
    assert model.body_names == ("base", "upper_arm", "forearm", "slider")
    assert model.joint_names == ("shoulder", "elbow", "wrist_slide")
    assert model.total_mass == pytest.approx(2.5 + 0.4 + 1.2 + 0.8 + 0.3 + 0.1)
    assert model.body_mass[0] == pytest.approx(2.9)
    assert model.body_mass[3] == pytest.approx(0.4)
    mount = pose((0.05, 0, 0.08), (0, 0, np.pi / 4))
    sensor = pose((0.04, 0.01, 0), (0, 0.3, 0))
    tool = sensor @ pose((0.02, 0, 0.01), (0.1, 0.2, 0.3))
    assert set(model.frames) == {"mount", "sensor", "tool"}
    for name, body, placement in [("mount", "base", mount), ("sensor", "slider", sensor),
                                  ("tool", "slider", tool)]:
        index, actual = model.frames[name]
        assert index == model.body_index(name=body)
        np.testing.assert_allclose(actual, placement, atol=1e-15)
    # The shoulder hangs from the merged mount: its placement is re-expressed on the base.
    shoulder = mount @ pose((0, 0, 0.04), (0.2, 0.1, -0.3))
    np.testing.assert_allclose(model.joint_placement[1], shoulder, atol=1e-15)
    # Axis "0 0.6 0.8" of the elbow, prismatic axis x of the slider.
    np.testing.assert_allclose(model.joint_basis[2, :, 0], [0, 0, 0, 0, 0.6, 0.8], atol=1e-15)
    np.testing.assert_allclose(model.joint_basis[3, :, 0], [1, 0, 0, 0, 0, 0])


def test_without_merging_fixed_links_are_bodies():
    # The massless tool link cannot be a body of its own.
    with pytest.raises(softloco.ModelError, match="'tool'"):
        load_urdf(ARM, merge_fixed=False)
    text = ARM.read_text().replace('<link name="tool"/>', '<link name="tool">' + INERTIAL.format(
        mass=0.01, ixx=0.01) + "</link>")
    model = loads_urdf(text, merge_fixed=False)
    assert model.body_names == ("base", "mount", "upper_arm", "forearm", "slider", "sensor",
                                "tool")
    assert model.joint_names == ("shoulder", "elbow", "wrist_slide")
    assert model.frames == {}
    assert model.nv == 3


def test_massless_link_may_not_be_its_own_body_unless_merged():
    text = robot(link("a"), link("tool", inertial=False), joint("j", "a", "tool", kind="fixed"))
    assert loads_urdf(text).nb == 1
    with pytest.raises(softloco.ModelError, match="'tool'.*no mass"):
        loads_urdf(text, merge_fixed=False)


def test_massless_root_merged_with_massive_child():
    text = robot(link("root", inertial=False), link("a"), link("b"),
                 joint("weld", "root", "a", kind="fixed", xyz="0 0 0.1"),
                 joint("j", "a", "b", xyz="0.2 0 0"))
    model = loads_urdf(text)
    assert model.body_names == ("root", "b")
    assert model.body_mass[0] == pytest.approx(1.0)
    np.testing.assert_allclose(model.body_com[0], np.array([0.01, 0.02, 0.13]))
    np.testing.assert_allclose(model.joint_placement[1][:3, 3], [0.2, 0, 0.1])


def test_depth_first_file_order():
    model = load_urdf(QUADRUPED)
    legs = ["fl", "fr", "hl", "hr"]
    assert model.body_names == ("trunk",) + tuple(
        f"{leg}_{part}" for leg in legs for part in ("hip", "thigh", "calf"))
    assert list(model.parent) == [-1] + [p for k in range(4) for p in (0, 3 * k + 1, 3 * k + 2)]
    assert set(model.frames) == {"imu"} | {f"{leg}_foot" for leg in legs}


def test_rpy_is_fixed_axis_roll_pitch_yaw():
    rpy = (0.3, -0.7, 1.1)
    expected = Rotation.from_euler("xyz", rpy).as_matrix()  # extrinsic x, y, z = Rz Ry Rx
    np.testing.assert_allclose(rpy_to_matrix(rpy), expected, atol=1e-15)
    text = robot(link("a"), link("b"), joint("j", "a", "b", xyz="1 2 3", rpy="0.3 -0.7 1.1"))
    model = loads_urdf(text)
    np.testing.assert_allclose(model.joint_placement[1][:3, :3], expected, atol=1e-15)
    np.testing.assert_allclose(model.joint_placement[1][:3, 3], [1, 2, 3])


def test_inertia_frame_rotation():
    model = loads_urdf(robot(link("a")))
    rotation = rpy_to_matrix((0.1, 0.2, 0.3))
    np.testing.assert_allclose(model.body_com[0], [0.01, 0.02, 0.03])
    np.testing.assert_allclose(model.body_rotational_inertia[0],
                               rotation @ np.diag([0.01, 0.02, 0.03]) @ rotation.T, atol=1e-15)


def test_defaults_axis_and_origin_and_normalises_axis():
    text = robot(link("a"), link("b"), link("c"),
                 '<joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint>',
                 joint("k", "b", "c", kind="prismatic", axis="0 3 4"))
    model = loads_urdf(text, gravity=(0, 0, -1))
    np.testing.assert_allclose(model.joint_basis[1, :, 0], [0, 0, 0, 1, 0, 0])
    np.testing.assert_allclose(model.joint_placement[1], np.eye(4))
    np.testing.assert_allclose(model.joint_basis[2, :, 0], [0, 0.6, 0.8, 0, 0, 0])
    np.testing.assert_allclose(model.gravity, [0, 0, -1])


def test_loads_urdf_equals_load_urdf():
    a = load_urdf(QUADRUPED)
    b = loads_urdf(QUADRUPED.read_text())
    c = loads_urdf(QUADRUPED.read_bytes())
    for other in (b, c):
        assert other.body_names == a.body_names
        np.testing.assert_array_equal(other.body_inertia, a.body_inertia)
        np.testing.assert_array_equal(other.joint_placement, a.joint_placement)


def test_limits_and_dynamics_are_ignored():
    text = robot(link("a"), link("b"),
                 '<joint name="j" type="revolute"><parent link="a"/><child link="b"/>'
                 '<limit lower="-1" upper="1" effort="1" velocity="1"/>'
                 '<dynamics damping="3" friction="2"/></joint>')
    assert loads_urdf(text).joint_names == ("j",)


# --------------------------------------------------------------------------------------------
# Errors
# --------------------------------------------------------------------------------------------


def raises(text, *fragments, merge_fixed=True):
    with pytest.raises(softloco.ModelError) as info:
        loads_urdf(text, merge_fixed=merge_fixed)
    for fragment in fragments:
        assert fragment in str(info.value), (fragment, str(info.value))
    return str(info.value)


def test_file_not_found(tmp_path):
    missing = tmp_path / "nowhere.urdf"
    with pytest.raises(softloco.ModelError, match="nowhere.urdf"):
        load_urdf(missing)


def test_file_not_xml(tmp_path):
    bad = tmp_path / "broken.urdf"
    bad.write_text("<robot><link name='a'>")
    with pytest.raises(softloco.ModelError, match="broken.urdf.*not valid XML"):
        load_urdf(bad)
    raises("this is not xml", "not valid XML")


def test_root_element_not_robot():
    raises("<sdf><link name='a'/></sdf>", "root element", "'sdf'", "<robot>")


def test_robot_without_links():
    raises("<robot name='empty'/>", "'empty'", "no <link>")


@pytest.mark.parametrize("role", ["parent", "child"])
def test_missing_parent_or_child_link(role):
    links = {"parent": "ghost", "child": "b"} if role == "parent" else {"parent": "a",
                                                                         "child": "ghost"}
    text = robot(link("a"), link("b"), joint("j", links["parent"], links["child"]))
    raises(text, f"missing {role}", "'ghost'", "'j'")


def test_joint_without_parent_element():
    raises(robot(link("a"), '<joint name="j" type="fixed"><child link="a"/></joint>'),
           "'j'", "<parent")


def test_link_child_of_two_joints():
    text = robot(link("a"), link("b"), link("c"), joint("j1", "a", "c"), joint("j2", "b", "c"))
    raises(text, "'c'", "'j1'", "'j2'", "child of two joints")


def test_cycle_is_detected():
    text = robot(link("root"), link("a"), link("b"), link("c"),
                 joint("ab", "a", "b"), joint("bc", "b", "c"), joint("ca", "c", "a"))
    message = raises(text, "cycle", "'ab'", "'bc'", "'ca'")
    assert "a" in message and "b" in message and "c" in message


def test_self_loop_is_a_cycle():
    raises(robot(link("a"), link("b"), joint("loop", "b", "b")), "cycle", "b <- b", "'loop'")


def test_cycle_without_root():
    raises(robot(link("a"), link("b"), joint("ab", "a", "b"), joint("ba", "b", "a")), "cycle")


def test_several_roots():
    raises(robot(link("a"), link("b"), link("c"), joint("j", "a", "c")),
           "root links", "'a'", "'b'", "exactly one root")


def test_duplicate_names():
    raises(robot(link("a"), link("a")), "link name", "'a'", "twice")
    raises(robot(link("a"), link("b"), link("c"), joint("j", "a", "b"), joint("j", "a", "c")),
           "joint name", "'j'", "twice")


@pytest.mark.parametrize("mass", ["0", "-1", "-0.0"])
def test_non_positive_mass(mass):
    raises(robot(link("heavy", mass=mass)), "'heavy'", "mass", str(float(mass)))


def test_inertia_not_positive_definite():
    raises(robot(link("a"), link("wobbly", ixx=-0.01), joint("j", "a", "wobbly")),
           "'wobbly'", "positive definite")
    # A zero principal moment (a rod): the tensor is singular.
    raises(robot(link("flat", ixx=0.0)), "'flat'", "positive definite")


def test_missing_mass_or_inertia_element():
    no_mass = robot('<link name="m"><inertial><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" '
                    'izz="1"/></inertial></link>')
    raises(no_mass, "'m'", "<mass>")
    no_inertia = robot('<link name="n"><inertial><mass value="1"/></inertial></link>')
    raises(no_inertia, "'n'", "<inertia>")
    no_izz = robot('<link name="z"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" '
                   'iyy="1" iyz="0"/></inertial></link>')
    raises(no_izz, "'z'", "'izz'")


@pytest.mark.parametrize("kind", ["revolute", "continuous", "prismatic"])
def test_zero_axis(kind):
    raises(robot(link("a"), link("b"), joint("bad_axis", "a", "b", kind=kind, axis="0 0 0")),
           "'bad_axis'", "axis", "[0.0, 0.0, 0.0]")


def test_zero_axis_of_fixed_joint_is_irrelevant():
    text = robot(link("a"), link("b"), joint("weld", "a", "b", kind="fixed", axis="0 0 0"))
    assert loads_urdf(text, merge_fixed=False).nb == 2


@pytest.mark.parametrize("kind", ["floating", "planar"])
def test_unsupported_joint_types(kind):
    raises(robot(link("a"), link("b"), joint("free_j", "a", "b", kind=kind)),
           "'free_j'", f"'{kind}'", "not supported")


def test_unknown_joint_type():
    raises(robot(link("a"), link("b"), joint("odd", "a", "b", kind="ball")), "'odd'", "'ball'")


@pytest.mark.parametrize(
    "xyz, rpy, axis, value",
    [("1 a 2", "0 0 0", "0 0 1", "1 a 2"), ("1 2", "0 0 0", "0 0 1", "1 2"),
     ("0 0 0", "0 nan 0", "0 0 1", "0 nan 0"), ("0 0 0", "0 0 0", "0 0 inf", "0 0 inf"),
     ("0 0 0", "0 0 0", "1,0,0", "1,0,0")],
)
def test_malformed_joint_numbers(xyz, rpy, axis, value):
    raises(robot(link("a"), link("b"), joint("garbled", "a", "b", xyz=xyz, rpy=rpy, axis=axis)),
           "'garbled'", value)


@pytest.mark.parametrize("mass", ["heavy", "1 2", "nan"])
def test_malformed_mass(mass):
    raises(robot(link("lump", mass=mass)), "'lump'", mass)


def test_malformed_inertia_value():
    text = robot('<link name="lump"><inertial><mass value="1"/><inertia ixx="0.1" ixy="zero" '
                 'ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>')
    raises(text, "'lump'", "ixy", "'zero'")


def test_non_positive_mass_also_without_merging():
    raises(robot(link("a"), link("b", mass="-2"), joint("j", "a", "b", kind="fixed")),
           "'b'", "-2.0", merge_fixed=False)
