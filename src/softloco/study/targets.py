"""What a study runs: a model file (its keys set by path) or a scenario (its options and the
fields of its parameter set).

A target checks a parameter's path when the study file is read (:meth:`check_path`), runs one
case (:meth:`run`: the result file written, the metrics returned as one flat row) and warms the
compiled kernels with a very short run (:meth:`warm`). Targets are plain picklable data: the
engine ships them to the workers.
"""

import copy
import inspect
import math
import re
import tomllib
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

from softloco.study.spec import suggestion

_TOKEN = re.compile(r'"([^"]*)"|([A-Za-z0-9_-]+)|\[(\d+)\]|(\.)')


def parse_path(path):
    """The keys of a path: ``beams.tail.stiffness[5]`` -> ['beams', 'tail', 'stiffness', 5];
    a key with dots or brackets is quoted: ``initial_state.q."tail.strain[0]"``. None if the
    path is malformed."""
    keys, position, dot = [], 0, True
    while position < len(path):
        match = _TOKEN.match(path, position)
        if match is None:
            return None
        quoted, bare, index, period = match.groups()
        if period:
            if dot:
                return None
            dot = True
        elif index is not None:
            if dot:
                return None
            keys.append(int(index))
        else:
            if not dot:
                return None
            keys.append(quoted if quoted is not None else bare)
            dot = False
        position = match.end()
    return keys if keys and not dot else None


def flat_metrics(metrics):
    """{name: number or string} of a metrics dict: a list becomes ``name[k]`` entries, None a
    NaN."""
    out = {}
    for name, value in metrics.items():
        if isinstance(value, list | tuple):
            out.update({f"{name}[{k}]": _cell(item) for k, item in enumerate(value)})
        else:
            out[name] = _cell(value)
    return out


def _cell(value):
    if value is None:
        return math.nan
    if hasattr(value, "item"):          # a NumPy scalar
        return value.item()
    return value


def _set(document, keys, value):
    """Set ``value`` at ``keys`` of the nested dicts and lists ``document`` (absent tables on
    the way added)."""
    for key in keys[:-1]:
        document = document.setdefault(key, {}) if isinstance(document, dict) else document[key]
    document[keys[-1]] = value


@dataclass(frozen=True)
class ModelFileTarget:
    """A model file: ``source`` (its path), ``text``, ``folder`` (where its URDF path starts),
    ``document`` (as tomllib reads it) and fixed ``options`` {path: value} applied to every
    case before the case's own values."""

    source: str
    text: str
    folder: str
    document: dict
    options: dict

    def check_path(self, path, error, table, key="path"):
        """Refuse a malformed path, or an index into what is not an array of that length.
        Keys absent from the file are tables or keys to add: the model file's own checks
        judge them when the first value is built (:func:`check_first_values`)."""
        keys = parse_path(path)
        if keys is None:
            raise error(table, key, path, "is not a path (keys separated by dots, indices in "
                                          "brackets, keys with dots quoted)")
        node = self.document
        for item in keys:
            if isinstance(item, int) and (not isinstance(node, list) or item >= len(node)):
                raise error(table, key, path, f"no item [{item}] there in {self.source}")
            if isinstance(item, str) and not isinstance(node, dict):
                raise error(table, key, path, f"{item!r}: not in a table in {self.source}")
            if isinstance(item, str) and item not in node:
                return
            node = node[item]

    def spec(self, values):
        """The :class:`~softloco.io.modelfile.ModelFile` of the file with the options and the
        case's ``values`` {path: value} set."""
        from softloco.io.modelfile import Reader

        document = copy.deepcopy(self.document)
        for path, value in {**self.options, **values}.items():
            _set(document, parse_path(path), value)
        return Reader(self.source, self.text, Path(self.folder)).read(document)

    def check_values(self, values):
        """Build the model of ``values`` (a ModelError for a key or a value it refuses)."""
        self.spec(values)

    def run(self, values, output):
        """Simulate the case; its result file at ``output``; the flat metrics."""
        spec = self.spec(values)
        trajectory = spec.simulate()
        trajectory.metadata["study_case"] = {"values": values, "options": self.options}
        trajectory.save(output, overwrite=True)
        return flat_metrics(spec.metrics(trajectory))

    def warm(self, values):
        """A run of 1/1000 of the duration (compiles the kernels); its metric names."""
        spec = self.spec(values)
        return list(flat_metrics(spec.metrics(spec.simulate(duration=spec.duration / 1000))))


def _fish_extras(run):
    """The dead fish's nose excursions: largest upstream displacement and largest |y| (m)."""
    nose = run.centre_line[:, 0]
    return {"max_upstream_m": float((nose[0, 0] - nose[:, 0]).max()),
            "max_abs_nose_y_m": float(abs(nose[:, 1]).max())}


def _scenarios():
    """{name: (run function, parameter class, named sets or None, extra metrics)}."""
    from softloco.scenarios import dead_fish_kvs, mav_hovering

    return {
        "mav-hovering": (mav_hovering.run, mav_hovering.MavParameters,
                         mav_hovering.PARAMETER_SETS, None),
        "dead-fish-kvs": (dead_fish_kvs.run, dead_fish_kvs.FishParameters, None, _fish_extras),
    }


#: options of a scenario's run that the engine sets itself
_ENGINE_OPTIONS = ("parameters", "output", "progress", "overwrite")


@dataclass(frozen=True)
class ScenarioTarget:
    """One of the paper's scenarios (``name``: 'mav-hovering' or 'dead-fish-kvs') with fixed
    ``options``. A path is an option of its ``run`` function (``cycles``, ``tethered``...),
    ``parameters.FIELD`` (a field of its parameter dataclass) or, for the MAV, ``parameters``
    (the named set, 'paper' or 'calibrated', that the fields change)."""

    name: str
    options: dict

    def paths(self):
        """The accepted paths."""
        run, cls, sets, _ = _scenarios()[self.name]
        options = [p for p in inspect.signature(run).parameters if p not in _ENGINE_OPTIONS]
        fields_ = [f"parameters.{f.name}" for f in fields(cls) if f.name != "name"]
        return options + fields_ + (["parameters"] if sets else [])

    def check_path(self, path, error, table, key="path"):
        if path not in self.paths():
            raise error(table, key, path, f"not an option of the scenario {self.name!r}"
                                          f"{suggestion(path, self.paths())}; the paths: "
                                          f"{self.paths()}")

    def arguments(self, values):
        """The keyword arguments of the scenario's run for the options and ``values``."""
        run, cls, sets, _ = _scenarios()[self.name]
        merged = {**self.options, **values}
        changes = {path.partition(".")[2]: value for path, value in merged.items()
                   if path.startswith("parameters.")}
        options = {path: value for path, value in merged.items()
                   if not path.startswith("parameters")}
        base = sets[merged.get("parameters", "calibrated")]() if sets else cls()
        return {"parameters": replace(base, **changes), **options}

    def check_values(self, values):
        """Build the parameter set of ``values`` (a ModelError for a value it refuses)."""
        self.arguments(values)

    def _run(self, values, **settings):
        run, _, _, extras = _scenarios()[self.name]
        arguments = {**self.arguments(values), **settings}
        result = run(**arguments)
        metrics = {**result.metrics, **(extras(result) if extras else {})}
        return result, flat_metrics(metrics)

    def run(self, values, output):
        """Run the case; its result file at ``output``; the flat metrics."""
        result, metrics = self._run(values)
        result.trajectory.metadata["study_case"] = {"values": values, "options": self.options,
                                                    "parameters": asdict(result.parameters)}
        result.trajectory.save(output, overwrite=True)
        return metrics

    def warm(self, values):
        """A run of a few milliseconds (compiles the kernels); its metric names."""
        return list(self._run(values, duration=0.005)[1])


def make_target(table, reader):
    """The target of a study's [target] table (``reader`` locates the errors)."""
    options = table.get("options", {})
    if ("model" in table) == ("scenario" in table):
        raise reader.error("target", "model", table.get("model"),
                           "give either model = 'FILE.toml' or scenario = 'NAME'")
    if "scenario" in table:
        names = sorted(_scenarios())
        if table["scenario"] not in names:
            raise reader.error("target", "scenario", table["scenario"],
                               f"unknown scenario{suggestion(table['scenario'], names)}; one "
                               f"of {names}")
        target = ScenarioTarget(table["scenario"], options)
    else:
        target = _model_target(table["model"], options, reader)
    for path in options:
        target.check_path(path, reader.error, "target", f"options.{path}")
    return target


def _model_target(name, options, reader):
    """The ModelFileTarget of the model file ``name`` (relative to the study file, or a
    shipped model file by its name)."""
    from softloco.scenarios.files import shipped_files

    path = reader.folder / name
    shipped = shipped_files().get(Path(name).name.removesuffix(".toml"))
    if not path.is_file() and shipped is not None:
        path = Path(str(shipped))
    try:
        text = path.read_text(encoding="utf-8")
        document = tomllib.loads(text)
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as error:
        raise reader.error("target", "model", name, f"cannot be read ({error})") from None
    return ModelFileTarget(str(path), text, str(path.parent), document, options)


def check_first_values(study):
    """Build each parameter's first value on the target (model files: the whole model), so
    that a key or a value the target refuses is reported before any case runs."""
    from softloco.study.designs import cases

    planned = cases(study) if study.design != "optimize" else []
    for p in study.parameters:
        given = [case.values[p.name] for case in planned if p.name in case.values]
        if not given and p.low is None:
            continue
        value = given[0] if given else p.from_unit(0.5)
        try:
            study.target.check_values({p.path: value})
        except (TypeError, ValueError) as error:        # softloco's errors are ValueErrors
            raise study.error(f"parameters.{p.name}", "path", p.path,
                              f"the target refuses the value {value!r}: {error}") from None
