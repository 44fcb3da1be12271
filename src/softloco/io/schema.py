"""The schema of model files (docs/model-files.md): every table, its keys, their types.

A model file is TOML data. Its fixed tables are described here key by key (:data:`TABLES`);
the objects it builds (joints, sections, discretizations, modal bases, material points,
profiles, flows, loads and laws) are tables whose ``kind`` names a class of a *family*
(:data:`FAMILIES`), their other keys being that class's keyword parameters, read from its
signature: a class added to a family's module later comes in without a change here.
"""

import inspect
from dataclasses import dataclass

from softloco import loads as _loads
from softloco.bodies import (
    AnguilliformHeight,
    AnguilliformWidth,
    BluntProfile,
    CantileverModes,
    CircularSection,
    EllipticProfile,
    EllipticSection,
    FloatingFrame,
    GeometricallyExact,
    NumericalModes,
    RitzPolynomials,
    TabulatedModes,
)
from softloco.bodies.beam import Beam
from softloco.integrate import beam_laws as _beam_laws
from softloco.integrate import laws as _laws
from softloco.integrate import wingbeat as _wingbeat
from softloco.integrate.beam_laws import BSplineEnvelope, PolynomialEnvelope, TabulatedEnvelope
from softloco.loads.flows import AmbientFlow
from softloco.loads.points import PointLoad
from softloco.model.inertia import RigidInertia
from softloco.model.joints import ExponentialJoint, FixedJoint, PrismaticJoint, RevoluteJoint
from softloco.model.points import ElongatedBody, LiftingSurface, PointCloud


@dataclass(frozen=True)
class Key:
    """One key of a table: its ``types`` (names of :data:`TYPES`), what it means (``doc``,
    with its unit and default), whether it is ``required``, its allowed ``choices``, and
    whether its numbers must be ``positive``."""

    types: tuple
    doc: str
    required: bool = False
    choices: tuple = ()
    positive: bool = False


#: value type -> what it accepts (the words of the error messages and of the reference page)
TYPES = {
    "number": "a number",
    "integer": "an integer",
    "boolean": "true or false",
    "string": "a string",
    "vector": "an array of numbers",
    "matrix": "an array of arrays of numbers",
    "strings": "an array of strings",
    "booleans": "an array of booleans",
    "table": "a table",
    "tables": "an array of tables",
    "placement": "a placement table {translation, rpy or rotation}",
    "object": "a table whose kind names a class of the family (its other keys: the class's "
              "keyword parameters)",
    "law": "a law table {kind = class name, parameters...} or a number",
    "laws": "a law or an array of laws",
}


def _keys(**keys):
    return keys


PLACEMENT = _keys(
    translation=Key(("vector",), "position (3,) m of the frame's origin in the parent frame; "
                                 "zero by default"),
    rpy=Key(("vector",), "orientation as fixed-axis roll, pitch, yaw (3,) rad, "
                         "R = Rz(yaw) Ry(pitch) Rx(roll) (the URDF convention); identity by "
                         "default"),
    rotation=Key(("matrix",), "orientation as a (3, 3) rotation matrix (columns: the frame's "
                              "axes in the parent frame); instead of rpy"),
)

#: table name -> {key: Key}; "<name>" tables are the entries of a table of named entries
TABLES = {
    "": _keys(
        format=Key(("string",), "the format's name and version, 'softloco-model 1'",
                   choices=("softloco-model 1",)),
        model=Key(("table",), "[model]: gravity and an included URDF robot"),
        bodies=Key(("table",), "[bodies.<name>]: rigid bodies"),
        beams=Key(("table",), "[beams.<name>]: Cosserat beams"),
        frames=Key(("table",), "[frames.<name>]: named frames on bodies"),
        flows=Key(("table",), "[flows.<name>]: ambient flows, named for the loads"),
        loads=Key(("tables",), "[[loads]]: loads of the environment (an array of tables)"),
        motions=Key(("table",), "[motions]: imposed joint motions, joint name -> time law"),
        torques=Key(("table",), "[torques]: joint torques, joint name -> torque law(s)"),
        initial_state=Key(("table",), "[initial_state]: the state at t = 0"),
        simulation=Key(("table",), "[simulation]: duration, integrator, samples"),
        outputs=Key(("table",), "[outputs]: what 'softloco run' writes"),
    ),
    "model": _keys(
        gravity=Key(("vector",), "gravitational acceleration (3,) m/s^2, world frame; "
                                 "(0, 0, -9.81) by default"),
        urdf=Key(("string",), "a URDF file (path relative to the model file) whose robot the "
                              "model starts from: its root link is the base, its links are "
                              "parents for bodies and beams"),
        merge_fixed=Key(("boolean",), "merge the URDF links welded by fixed joints into their "
                                      "parent's body, keeping them as frames (default true)"),
    ),
    "bodies.<name>": _keys(
        parent=Key(("string",), "the body, beam (its tip), frame or URDF link it hangs from; "
                                "none: the body is the free-floating base"),
        joint=Key(("object",), "the joint to the parent (family joint); required with a parent"),
        joint_name=Key(("string",), "the joint's name (the body's name by default)"),
        placement=Key(("placement",), "pose of the joint frame in the parent's frame"),
        mass=Key(("number",), "kg", required=True),
        com=Key(("vector",), "centre of mass (3,) m, body frame; zero by default"),
        inertia=Key(("vector", "matrix"), "rotational inertia about the centre of mass, body "
                                          "axes, kg m^2: (3, 3) or its diagonal (3,)",
                    required=True),
        points=Key(("object",), "material points where loads act (family points)"),
    ),
    "beams.<name>": _keys(
        parent=Key(("string",), "the body, beam (its tip), frame or URDF link the root is "
                                "clamped to; none: the first segment is the free-floating base"),
        placement=Key(("placement",), "pose of the root section frame in the parent's frame"),
        discretization=Key(("object",), "how the beam becomes bodies (family discretization); "
                                        "GeometricallyExact with 20 segments by default"),
        length=Key(("number",), "rest length, m", required=True),
        section=Key(("object",), "cross-section (family section)", required=True),
        density=Key(("number",), "kg/m^3", required=True),
        young_modulus=Key(("number",), "E, Pa (with shear_modulus, unless stiffness is given)"),
        shear_modulus=Key(("number",), "G, Pa"),
        stiffness=Key(("vector",), "section stiffness (EA, GA_n, GA_a, GJ, EI_n, EI_a) (6,) in "
                                   "N, N, N, N m^2, N m^2, N m^2; overrides the moduli"),
        damping=Key(("vector",), "viscous constants per strain component (6,); zero by default"),
        strains=Key(("string", "booleans"), "free strain components: a preset (reissner, "
                                            "inextensible-reissner, kirchhoff, "
                                            "inextensible-kirchhoff, planar-bending, torsion) "
                                            "or 6 booleans; kirchhoff by default"),
        rest_strain=Key(("vector",), "xi_rest (6,); straight (1, 0, 0, 0, 0, 0) by default"),
        shear_coefficient=Key(("number",), "Timoshenko factor k in k G A; 1 by default"),
    ),
    "frames.<name>": _keys(
        body=Key(("string",), "the body, frame or URDF link carrying the frame", required=True),
        placement=Key(("placement",), "pose of the frame in that body's (or frame's) frame"),
    ),
    "placement": PLACEMENT,
    "initial_state": _keys(
        position=Key(("vector",), "base position (3,) m, world frame; zero by default"),
        rpy=PLACEMENT["rpy"],
        rotation=PLACEMENT["rotation"],
        twist=Key(("vector",), "base twist [v; w] (6,) m/s, rad/s, base frame; zero by default"),
        q=Key(("table",), "joint coordinates: joint name -> number or array (one per degree of "
                          "freedom); zero by default"),
        dq=Key(("table",), "joint velocities, as q; zero by default"),
    ),
    "simulation": _keys(
        duration=Key(("number",), "simulated time, s", required=True, positive=True),
        method=Key(("string",), "integrator; dop853 by default",
                   choices=("dop853", "dopri5", "radau", "rk4", "verlet")),
        rtol=Key(("number",), "relative tolerance; 1e-6 by default", positive=True),
        atol=Key(("number", "vector"), "absolute tolerance: one, or one per component of the "
                                       "state [theta, base twist, q, dq]; 1e-9 by default",
                 positive=True),
        dt=Key(("number",), "step of rk4, verlet or adaptive=false, first step otherwise, s",
               positive=True),
        adaptive=Key(("boolean",), "adapt the step (true by default)"),
        max_step=Key(("number",), "largest step, s", positive=True),
        min_step=Key(("number",), "smallest step, s (a smaller one stops the run)",
                     positive=True),
        samples=Key(("integer",), "evenly spaced output samples on [0, duration]; 201 by "
                                  "default", positive=True),
        sample_times=Key(("vector",), "increasing output times, s (instead of samples)"),
        fixed_base=Key(("boolean",), "hold the base acceleration at zero (false by default)"),
        max_energy=Key(("number",), "divergence limit on the energy, J", positive=True),
        max_strain=Key(("number",), "divergence limit on a sprung joint's deformation; 2 pi "
                                    "by default", positive=True),
    ),
    "outputs": _keys(
        name=Key(("string",), "stem of the files 'softloco run' writes (<name>.h5, "
                              "<name>_metrics.json, <name>_overview.png); the model file's "
                              "stem by default"),
        figures=Key(("boolean",), "write the figure of the base position and the energies "
                                  "(true by default)"),
    ),
}

#: tables of named entries: top-level key -> the schema of each entry
NAMED = {"bodies": "bodies.<name>", "beams": "beams.<name>", "frames": "frames.<name>"}


def _subclasses(module, base):
    """The public classes of ``module`` derived from ``base`` (``base`` itself excluded)."""
    return tuple(value for name, value in vars(module).items()
                 if not name.startswith("_") and inspect.isclass(value)
                 and issubclass(value, base) and value is not base)


def law_classes():
    """The law classes of :mod:`softloco.integrate.laws` (time laws and torque laws), the
    whole-beam laws of :mod:`softloco.integrate.beam_laws` and the motion controllers of
    :mod:`softloco.integrate.wingbeat`, looked up when a file is read, so that laws added there
    need no change here."""
    return (_subclasses(_laws, _laws.TimeLaw) + _subclasses(_laws, _laws.TorqueLaw)
            + _subclasses(_beam_laws, _laws.BeamLaw)
            + _subclasses(_wingbeat, _laws.MotionController))


#: parameters of laws whose table is a mapping {joint key: weights}, passed as it is
LAW_MAPPINGS = ("joints",)
#: parameters given as a placement table {translation, rpy or rotation} (or a (4, 4) matrix)
POSE_PARAMETERS = ("frame", "target_pose")


#: family -> the classes (or functions) a ``kind`` may name; the laws are :func:`law_classes`
FAMILIES = {
    "joint": (FixedJoint, RevoluteJoint, PrismaticJoint, ExponentialJoint),
    "points": (ElongatedBody, LiftingSurface, PointCloud),
    "section": (EllipticSection, CircularSection),
    "profile": (EllipticProfile, BluntProfile, AnguilliformWidth, AnguilliformHeight),
    "discretization": (GeometricallyExact, FloatingFrame),
    "basis": (CantileverModes, RitzPolynomials, TabulatedModes, NumericalModes),
    "flow": _subclasses(_loads, AmbientFlow),
    "load": _subclasses(_loads, PointLoad),
    "beam": (Beam,),
    "inertia": (RigidInertia,),
    "envelope": (PolynomialEnvelope, TabulatedEnvelope, BSplineEnvelope),
}

#: keys whose object is of a family other than their name's; an object under any other key
#: (a size, a chord) is a profile
KEY_FAMILIES = {"joint": "joint", "points": "points", "section": "section",
                "discretization": "discretization", "basis": "basis", "flow": "flow",
                "fill": "flow", "beam": "beam", "inertia": "inertia"}


def family(name):
    """{class name: class} of the family ``name`` (the laws' looked up now)."""
    members = law_classes() if name == "law" else FAMILIES[name]
    return {member.__name__: member for member in members}


def parameters(cls):
    """{keyword: required} of the constructor of ``cls`` (a class or a factory function)."""
    return {name: parameter.default is inspect.Parameter.empty
            for name, parameter in inspect.signature(cls).parameters.items()
            if parameter.kind not in (parameter.VAR_POSITIONAL, parameter.VAR_KEYWORD)}


def beam_keys():
    """The keys of a [beams.<name>] table that are :class:`Beam` parameters."""
    return set(parameters(Beam))
