"""Model files: a model, its environment and its run as TOML data (docs/model-files.md).

:func:`load_model_file` reads a file with the standard library's ``tomllib`` (data only:
nothing in it is executed) into a :class:`ModelFile`: the compiled model, the initial state,
the loads, the joint laws and the integrator settings, ready for :meth:`ModelFile.simulate`.
The tables and keys are those of :mod:`softloco.io.schema`; every problem raises a
:class:`~softloco.ModelError` naming the file, the table and the key (and the line when one is
found), an unknown name with the nearest valid ones.
"""

import difflib
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from softloco.bodies.beam import Beam
from softloco.errors import ModelError, SoftlocoError
from softloco.integrate.laws import MotionController, compile_laws
from softloco.integrate.runner import simulate
from softloco.io.schema import (
    KEY_FAMILIES,
    LAW_MAPPINGS,
    NAMED,
    POSE_PARAMETERS,
    TABLES,
    TYPES,
    Key,
    beam_keys,
    family,
    parameters,
)
from softloco.io.urdf import rpy_to_matrix, urdf_builder
from softloco.loads.points import compile_point_loads
from softloco.model.builder import ModelBuilder
from softloco.model.inertia import RigidInertia
from softloco.state import State

FORMAT = "softloco-model 1"
#: TOML has no null: in a law's array, this string stands for None (no law on that entry)
NONE = "none"


@dataclass(frozen=True)
class ModelFile:
    """What a model file describes.

    ``name`` (the file's stem, or ``[outputs] name``), ``source`` (its path) and ``text``;
    ``model``; ``initial_state``; ``duration`` (s); ``loads`` (list), ``flows`` ({name: flow}),
    ``motions`` and ``torques`` ({joint: law or laws}); ``settings``, the other keyword
    arguments of :func:`softloco.simulate` the file gives; ``figures``: whether
    ``softloco run`` writes the momentum and energy figure.
    """

    name: str
    source: str
    text: str
    model: object
    initial_state: State
    duration: float
    loads: list = field(default_factory=list)
    flows: dict = field(default_factory=dict)
    motions: dict = field(default_factory=dict)
    torques: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)
    figures: bool = True

    def simulate(self, output=None, **changes):
        """Run the file's simulation (:func:`softloco.simulate`); ``changes`` override its
        ``duration`` and settings (``samples``, ``method``, ``progress``, ``overwrite``...).
        The trajectory's metadata (and ``output``, written again) hold the file's text."""
        settings = {**self.settings, **changes}
        duration = settings.pop("duration", self.duration)
        trajectory = simulate(self.model, self.initial_state, duration, motions=self.motions,
                              torques=self.torques, loads=self.loads, output=output, **settings)
        trajectory.metadata["model_file"] = {"name": self.name, "source": self.source,
                                             "text": self.text}
        if output is not None:
            trajectory.save(output, overwrite=True)
        return trajectory


    def metrics(self, trajectory):
        """What a run of this file gives in numbers: the model's size and mass, the base's
        displacement (m, world frame) and mean speed (m/s) over the run, the final and largest
        kinetic energy (J), and the integrator's statistics."""
        position = trajectory.base_pose[:, :3, 3]
        displacement = position[-1] - position[0]
        duration = float(trajectory.time[-1] - trajectory.time[0])
        return {
            "model_file": self.source,
            "bodies": self.model.nb,
            "coordinates": self.model.nv,
            "total_mass_kg": float(self.model.total_mass),
            "duration_s": float(trajectory.time[-1]),
            "base_displacement_m": displacement.tolist(),
            "mean_base_speed_m_s": float(np.linalg.norm(displacement) / duration)
            if duration > 0 else math.nan,
            "final_kinetic_energy_J": float(trajectory.kinetic_energy[-1]),
            "max_kinetic_energy_J": float(trajectory.kinetic_energy.max()),
            "status": trajectory.status,
            "steps": int(trajectory.statistics.steps),
            "wall_time_s": float(trajectory.statistics.wall_time),
        }


def load_model_file(path):
    """Read the model file ``path`` (TOML) into a :class:`ModelFile`; a ``[model] urdf`` path
    is relative to the file's folder."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise ModelError(f"{path}: cannot be read ({error})") from None
    return loads_model_file(text, str(path), path.parent)


def loads_model_file(text, source="<text>", folder="."):
    """Read a model file given as the string ``text``; ``source`` names it in errors and
    ``folder`` is where a ``[model] urdf`` path starts."""
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ModelError(f"{source}: not valid TOML ({error})") from None
    return Reader(source, text, Path(folder)).read(document)


def _suggestion(name, names):
    """' (did you mean ...?)' with the names nearest to ``name``, or ''."""
    close = difflib.get_close_matches(str(name), [str(n) for n in names], n=3, cutoff=0.6)
    return f" (did you mean {' or '.join(map(repr, close))}?)" if close else ""


def _is_number(value):
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _is_integer(value):
    return isinstance(value, int) and not isinstance(value, bool)


def _is_list_of(check):
    return lambda value: isinstance(value, list) and all(check(item) for item in value)


def _is_law(value):
    return isinstance(value, dict) or _is_number(value)


#: schema type -> whether a value read by tomllib is of it
_CHECKS = {
    "number": _is_number,
    "integer": _is_integer,
    "boolean": lambda value: isinstance(value, bool),
    "string": lambda value: isinstance(value, str),
    "vector": _is_list_of(_is_number),
    "matrix": lambda value: bool(value) and _is_list_of(_is_list_of(_is_number))(value),
    "strings": _is_list_of(lambda value: isinstance(value, str)),
    "booleans": _is_list_of(lambda value: isinstance(value, bool)),
    "table": lambda value: isinstance(value, dict),
    "tables": _is_list_of(lambda value: isinstance(value, dict)),
    "placement": lambda value: isinstance(value, dict),
    "object": lambda value: isinstance(value, dict),
    "law": _is_law,
    "laws": lambda value: _is_law(value) or _is_list_of(_is_law)(value),
}


def _has_type(value, kind):
    """Whether ``value`` (read by tomllib) is of the schema type ``kind``."""
    return _CHECKS[kind](value)


class Reader:
    """Reads one document (``read``) or one object of it (``construct``, ``argument``): errors
    name ``source``, the table and the key, and the line of the key in ``text`` when it is
    found."""

    def __init__(self, source, text, folder):
        self.source, self.text, self.folder = source, text, folder
        self.lines = text.splitlines()
        self.flows = {}

    # -- errors ---------------------------------------------------------------------------

    def _line(self, table, key):
        """1-based line of ``key`` (its first part) in the table ``table`` (its header line if
        the key is not found; None if neither is)."""
        name = re.sub(r"\[\d+\]$", "", table)
        index = int(re.search(r"\[(\d+)\]$", table).group(1)) if table.endswith("]") else 0
        header = re.compile(r"^\s*\[{1,2}\s*" + r"\s*\.\s*".join(
            re.escape(part) for part in name.split(".")) + r"\s*\]{1,2}\s*(#.*)?$")
        starts = [k for k, line in enumerate(self.lines) if header.match(line)] if name else [-1]
        if len(starts) <= index:
            return None
        first = (key or "").split(".")[0].split("[")[0]
        assignment = re.compile(r"^\s*[\"']?" + re.escape(first) + r"[\"']?\s*=")
        for k in range(starts[index] + 1, len(self.lines)):
            if re.match(r"^\s*\[", self.lines[k]):
                break
            if first and assignment.match(self.lines[k]):
                return k + 1
        nested = self._line(f"{name}.{first}" if name else first,
                            key.partition(".")[2]) if first and index == 0 else None
        return nested or (starts[index] + 1 if starts[index] >= 0 else None)

    def _where(self, table, key, hint=""):
        """``<file>: [table] key`` and `` (line n)`` of an error: the line of ``key``, else of
        the key ``hint`` (the field an error message starts with), else of the table."""
        line = self._line(table, key or hint.split(" = ")[0].strip())
        names = " ".join(part for part in (f"[{table}]" if table else "", key) if part)
        return f"{self.source}: {names}", f" (line {line})" if line else ""

    def error(self, table, key, value, requirement):
        """A ModelError: ``<file>: [table] key = value: requirement (line n)``."""
        where, at = self._where(table, key)
        text = repr(value)
        text = text if len(text) <= 200 else text[:200] + "..."
        return ModelError(f"{where} = {text}: {requirement}{at}")

    def located(self, table, key, error):
        """``error`` (raised by softloco for this key's value) as a ModelError naming the
        file, the table and the key."""
        where, at = self._where(table, key, str(error))
        return ModelError(f"{where}: {error}{at}")

    def call(self, table, key, function, *args, **kwargs):
        """``function(*args, **kwargs)``, a failure becoming :meth:`located` (TypeError and
        ValueError too: a constructor given a value of the wrong kind)."""
        try:
            return function(*args, **kwargs)
        except (SoftlocoError, TypeError, ValueError) as error:
            raise self.located(table, key, error) from None

    # -- tables ---------------------------------------------------------------------------

    def table(self, value, schema, table, key=None, keys=None):
        """``value`` checked as a table of the schema ``schema`` (TABLES key, or the {key: Key}
        ``keys``): a dict, no unknown key, the required keys present, each of its types."""
        keys = TABLES[schema] if keys is None else keys
        where = f"[{key or table}]" if key or table else "the file's top level"
        if not isinstance(value, dict):
            raise self.error(table, key or "", value, "must be a table")
        prefix = f"{key}." if key else ""
        for name, item in value.items():
            if name not in keys:
                raise self.error(table, prefix + name, item,
                                 f"unknown key of {where}{_suggestion(name, keys)}")
            spec = keys[name]
            if not any(_has_type(item, kind) for kind in spec.types):
                raise self.error(table, prefix + name, item,
                                 f"must be {' or '.join(TYPES[t] for t in spec.types)}")
            if spec.positive and not np.all(np.asarray(item, dtype=float) > 0):
                raise self.error(table, prefix + name, item, "must be > 0")
            if spec.choices and item not in spec.choices:
                raise self.error(table, prefix + name, item,
                                 f"must be one of {list(spec.choices)}"
                                 f"{_suggestion(item, spec.choices)}")
        for name, spec in keys.items():
            if spec.required and name not in value:
                raise self.error(table, prefix + name, None, "is required")
        return value

    def placement(self, value, table, key):
        """(4, 4) pose of a placement table; None for None (the builder's default: identity,
        or at a beam's tip the tip strain joint for a fixed joint)."""
        if value is None:
            return None
        self.table(value, "placement", table, key)
        return self.pose(value, "translation", table, f"{key}.")

    def pose(self, value, position, table, prefix):
        """(4, 4) pose of the keys ``position`` (3,) m and ``rpy`` or ``rotation`` of the
        table ``value`` (identity for what is absent); ``prefix`` is the keys' path."""
        g = np.eye(4)
        if "rpy" in value and "rotation" in value:
            raise self.error(table, f"{prefix}rotation", value["rotation"],
                             "give rpy or rotation, not both")
        g[:3, 3] = self.vector(value.get(position, [0.0, 0.0, 0.0]), 3, table, prefix + position)
        if "rpy" in value:
            g[:3, :3] = rpy_to_matrix(self.vector(value["rpy"], 3, table, f"{prefix}rpy"))
        elif "rotation" in value:
            rotation = self.matrix(value["rotation"], (3, 3), table, f"{prefix}rotation")
            if np.abs(rotation @ rotation.T - np.eye(3)).max() > 1e-9 or np.linalg.det(
                    rotation) < 0:
                raise self.error(table, f"{prefix}rotation", value["rotation"],
                                 "must be a rotation matrix (orthonormal, determinant +1)")
            g[:3, :3] = rotation
        return g

    def vector(self, value, size, table, key):
        if not _has_type(value, "vector") or len(value) != size:
            raise self.error(table, key, value, f"must be an array of {size} numbers")
        return np.array(value, dtype=float)

    def matrix(self, value, shape, table, key):
        if not _has_type(value, "matrix") or len(value) != shape[0] or any(
                len(row) != shape[1] for row in value):
            raise self.error(table, key, value, f"must be a {shape[0]} x {shape[1]} array of "
                                                "arrays of numbers")
        return np.array(value, dtype=float)

    # -- objects of a family --------------------------------------------------------------

    def construct(self, value, family_name, table, key, context=None):
        """The object of the table ``value`` (at ``key`` of ``table``, "" for the table
        itself): its ``kind`` names a class of ``family_name``, its other keys are the class's
        keyword parameters (``context`` fills parameters the tables leave out, nested ones
        too: a modal basis's length, the beam)."""
        members = family(family_name)
        prefix = f"{key}." if key else ""
        if not isinstance(value, dict) or not isinstance(value.get("kind"), str):
            raise self.error(table, key or "kind", value,
                             f"must be a table with kind = one of {sorted(members)}")
        name = value["kind"]
        if name not in members:
            raise self.error(table, prefix + "kind", name,
                             f"unknown {family_name}{_suggestion(name, members)}; one of "
                             f"{sorted(members)}")
        cls = members[name]
        accepted = parameters(cls)
        arguments = {}
        for parameter, item in value.items():
            if parameter == "kind":
                continue
            if parameter not in accepted:
                raise self.error(table, prefix + parameter, item,
                                 f"not a parameter of {name}{_suggestion(parameter, accepted)};"
                                 f" its parameters: {sorted(accepted)}")
            arguments[parameter] = self.argument(item, table, prefix + parameter, parameter,
                                                 context, family_name)
        for parameter, required in accepted.items():
            if parameter not in arguments and context and parameter in context:
                arguments[parameter] = context[parameter]
            elif required and parameter not in arguments:
                raise self.error(table, prefix + parameter, None, f"is required by {name}")
        return self.call(table, key or "kind", cls, **arguments)

    def argument(self, value, table, key, parameter, context=None, enclosing=None):
        """A constructor argument: nested objects built (a placement for ``frame``; in a law,
        a law, and in a law's array the string :data:`NONE` for Python's None; else the object
        of the parameter's family, or a profile), a named flow for ``flow``, other values as
        they are; ``enclosing`` is the family of the object whose argument it is."""
        if parameter == "flow" and isinstance(value, str):
            if value not in self.flows:
                raise self.error(table, key, value,
                                 f"no [flows.{value}] table{_suggestion(value, self.flows)}")
            return self.flows[value]
        if enclosing == "law" and isinstance(value, list):   # laws among numbers (a target)
            return [self.construct(item, "law", table, f"{key}[{k}]") if isinstance(item, dict)
                    else None if item == NONE else item for k, item in enumerate(value)]
        if not isinstance(value, dict) or (enclosing == "law" and parameter in LAW_MAPPINGS):
            return value
        if parameter in POSE_PARAMETERS:
            return self.placement(value, table, key)
        if enclosing == "law":      # a law inside a law (a PD's target), or a beam law's envelope
            nested = "envelope" if parameter == "amplitude" else "law"
        else:
            nested = KEY_FAMILIES.get(parameter, "profile")
        return self.construct(value, nested, table, key, context)

    # -- the document ---------------------------------------------------------------------

    def read(self, document):
        """The :class:`ModelFile` of the parsed ``document``."""
        self.table(document, "", "")
        for name, schema in NAMED.items():
            for entry, value in document.get(name, {}).items():
                self.table(value, schema, f"{name}.{entry}")
        if "simulation" not in document:
            raise self.error("", "simulation", None,
                             "is required (a [simulation] table with its duration)")
        model = self.model(document)
        self.flows = {name: self.construct(value, "flow", f"flows.{name}", "")
                      for name, value in document.get("flows", {}).items()}
        loads = self.loads(document.get("loads", []), model)
        motions = self.laws(document.get("motions", {}), "motions", model)
        torques = self.laws(document.get("torques", {}), "torques", model)
        self.call("motions", "", compile_laws, model, motions, torques)
        simulation = self.table(document.get("simulation"), "simulation", "simulation")
        settings = {key: value for key, value in simulation.items() if key != "duration"}
        outputs = self.table(document.get("outputs", {}), "outputs", "outputs")
        return ModelFile(
            name=outputs.get("name", Path(self.source).stem), source=self.source, text=self.text,
            model=model, initial_state=self.initial_state(document.get("initial_state", {}),
                                                          model),
            duration=float(simulation["duration"]), loads=loads, flows=self.flows,
            motions=motions, torques=torques, settings=settings,
            figures=outputs.get("figures", True))

    def model(self, document):
        """The :class:`Model` of [model], [bodies], [beams] and [frames]."""
        settings = self.table(document.get("model", {}), "model", "model")
        gravity = self.vector(settings.get("gravity", [0.0, 0.0, -9.81]), 3, "model", "gravity")
        if "urdf" in settings:
            path = self.folder / settings["urdf"]
            if not path.is_file():
                raise self.error("model", "urdf", settings["urdf"],
                                 f"no such file ({path})")
            builder = self.call("model", "urdf", urdf_builder, path, gravity,
                                settings.get("merge_fixed", True))
        else:
            builder = self.call("model", "gravity", ModelBuilder, gravity)
        self.add_parts(builder, document, bool(builder.names()))
        return self.call("model", "", builder.build)

    def add_parts(self, builder, document, has_base):
        """Add the bodies, beams and frames depth first from the base (the one body or beam
        without a parent, unless a URDF gave it), then from the URDF's links: after each part,
        the parts that hang from it, in file order (bodies, then beams, then frames)."""
        pending = [(table, name, value) for table in ("bodies", "beams", "frames")
                   for name, value in document.get(table, {}).items()]
        bases = [item for item in pending if item[0] != "frames" and "parent" not in item[2]]
        if has_base and bases:
            raise self.error(f"{bases[0][0]}.{bases[0][1]}", "parent", None,
                             "is required: the URDF's root link is the base")
        if not has_base and len(bases) != 1:
            raise self.error("", "bodies", [f"{t}.{n}" for t, n, _ in bases],
                             "exactly one body or beam must have no parent (the base)")
        if bases:
            self._add_subtree(builder, bases[0], pending)
        while pending:
            ready = [item for item in pending if _parent(item) in builder]
            if not ready:
                table, name, value = pending[0]
                key = "body" if table == "frames" else "parent"
                known = [n for _, n, _ in pending] + list(builder.names())
                raise self.error(f"{table}.{name}", key, value[key],
                                 "no body, beam, frame or link of that name (or parents in a "
                                 f"cycle){_suggestion(value[key], known)}")
            self._add_subtree(builder, ready[0], pending)

    def _add_subtree(self, builder, item, pending):
        """Add ``item`` (table, name, value), then, depth first, the pending parts on it."""
        pending.remove(item)
        getattr(self, f"add_{item[0]}")(builder, item[1], item[2])
        for child in [other for other in pending if _parent(other) == item[1]]:
            if child in pending:
                self._add_subtree(builder, child, pending)

    def add_bodies(self, builder, name, value):
        """Add the rigid body of the table [bodies.name] (the base if it has no parent)."""
        table = f"bodies.{name}"
        inertia = self.call(table, "", RigidInertia, value["mass"],
                            self.vector(value.get("com", [0.0, 0.0, 0.0]), 3, table, "com"),
                            self.inertia(value["inertia"], table))
        points = (self.construct(value["points"], "points", table, "points")
                  if "points" in value else None)
        if "parent" not in value:
            for key in ("joint", "joint_name", "placement"):
                if key in value:
                    raise self.error(table, key, value[key], "the base has no joint")
            self.call(table, "", builder.add_base, name, inertia, points=points)
            return
        if "joint" not in value:
            raise self.error(table, "joint", None, "is required (the joint to the parent)")
        joint = self.construct(value["joint"], "joint", table, "joint")
        self.call(table, "parent", builder.add_body, name, value["parent"], joint, inertia,
                  self.placement(value.get("placement"), table, "placement"),
                  value.get("joint_name"), points=points)

    def inertia(self, value, table):
        """(3, 3) rotational inertia of a diagonal (3,) or a matrix."""
        if _has_type(value, "vector"):
            return np.diag(self.vector(value, 3, table, "inertia"))
        return self.matrix(value, (3, 3), table, "inertia")

    def add_beams(self, builder, name, value):
        """Add the beam of the table [beams.name]: its Beam, discretized as it says."""
        table = f"beams.{name}"
        physical = {key: self.argument(item, table, key, key) for key, item in value.items()
                    if key in beam_keys()}
        beam = self.call(table, "", Beam, **physical)
        discretization = None
        if "discretization" in value:
            discretization = self.construct(value["discretization"], "discretization", table,
                                            "discretization",
                                            context={"length": beam.length, "beam": beam})
        self.call(table, "parent", builder.add_beam, name, beam, value.get("parent"),
                  self.placement(value.get("placement"), table, "placement"), discretization)

    def add_frames(self, builder, name, value):
        """Add the frame of the table [frames.name]."""
        table = f"frames.{name}"
        self.call(table, "body", builder.add_frame, name, value["body"],
                  self.placement(value.get("placement"), table, "placement"))

    def loads(self, entries, model):
        """The [[loads]] objects, each checked on ``model``."""
        if not isinstance(entries, list):
            raise self.error("", "loads", entries, "must be an array of tables [[loads]]")
        out = []
        for k, value in enumerate(entries):
            table = f"loads[{k}]"
            load = self.construct(value, "load", table, "")
            self.call(table, "kind", compile_point_loads, model, [load])
            out.append(load)
        return out

    def laws(self, value, table, model):
        """{key: law or [laws]} of [motions] or [torques]. Each key is checked by the laws'
        own compilation (:func:`~softloco.integrate.laws.compile_laws`: joints by name or
        ``joint[k]``, beams for whole-beam laws, the base body for base controllers), its
        error located at the key; a motion controller (keyed by the base body), which
        modulates the laws of other keys, is checked with all of them, after them."""
        self.table(value, "", table, keys=_any_keys(value))
        out = {}
        for key, item in value.items():
            if isinstance(item, list):
                out[key] = [self.law(law, table, f"{key}[{k}]") for k, law in enumerate(item)]
            else:
                out[key] = self.law(item, table, key)
        controllers = [key for key, law in out.items() if isinstance(law, MotionController)]
        for key in out:
            if key not in controllers:
                self.call(table, key, compile_laws, model, **{table: {key: out[key]}})
        for key in controllers:
            self.call(table, key, compile_laws, model, **{table: out})
        return out

    def law(self, value, table, key):
        """A law object, or a number (a constant torque) as it is."""
        if _is_number(value):
            return value
        return self.construct(value, "law", table, key)

    def initial_state(self, value, model):
        """The State of [initial_state] (at rest at the origin by default)."""
        self.table(value, "initial_state", "initial_state")
        pose = self.pose(value, "position", "initial_state", "")
        twist = self.vector(value.get("twist", [0.0] * 6), 6, "initial_state", "twist")
        q = self.coordinates(value.get("q", {}), model, model.nq, "q")
        dq = self.coordinates(value.get("dq", {}), model, model.nv, "dq")
        return self.call("initial_state", "", State, pose, twist, q, dq)

    def coordinates(self, value, model, size, key):
        """(size,) vector of a table {joint: number or array}."""
        self.table(value, "", "initial_state", key, keys=_any_keys(value))
        out = np.zeros(size)
        for joint, item in value.items():
            if joint not in model.joint_names:
                raise self.error("initial_state", f"{key}.{joint}", item,
                                 f"no joint of that name with degrees of freedom"
                                 f"{_suggestion(joint, model.joint_names)}")
            where = model.joint_slice(joint)
            count = where.stop - where.start
            values = [item] if _is_number(item) else item
            out[where] = self.vector(values, count, "initial_state", f"{key}.{joint}")
        return out


def _parent(item):
    """The parent name of a pending part (table, name, value) of the model."""
    table, _, value = item
    return value.get("body" if table == "frames" else "parent")


def _any_keys(value):
    """A schema accepting every key of ``value`` as a table or a value (entries checked by
    the caller)."""
    kinds = ("table", "number", "vector", "law", "laws", "string")
    return {name: Key(kinds, "") for name in (value or {})}
