"""Study files: what to run, what to vary, how, and what to collect (docs/studies.md).

:func:`load_study` reads a TOML study file into a :class:`Study` and checks all of it before
any case runs: the target (a model file or a scenario), every parameter's path on that target,
its values or range, the design and the optimisation's settings. Every problem raises a
:class:`StudyError` naming the file, the table and the key.
"""

import difflib
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from softloco.errors import SoftlocoError, field_error

FORMAT = "softloco-study 1"
DESIGNS = ("list", "grid", "random", "lhs", "sobol", "optimize")
SCALES = ("linear", "log")

#: table -> {key: (types, required)}; types are Python types of the values tomllib reads
_NUMBER = (int, float)
KEYS = {
    "": {"format": ((str,), False), "name": ((str,), False), "target": ((dict,), True),
         "parameters": ((dict,), True), "design": ((dict,), True), "metrics": ((dict,), False),
         "optimize": ((dict,), False), "table": ((dict,), False)},
    "target": {"model": ((str,), False), "scenario": ((str,), False),
               "options": ((dict,), False)},
    "parameters.<name>": {"path": ((str,), True), "values": ((list,), False),
                          "low": (_NUMBER, False), "high": (_NUMBER, False),
                          "count": ((int,), False), "scale": ((str,), False)},
    "design": {"kind": ((str,), True), "samples": ((int,), False), "seed": ((int,), False),
               "cases": ((list,), False)},
    "metrics": {"collect": ((list,), False)},
    "optimize": {"method": ((str,), False), "targets": ((dict,), True),
                 "scales": ((dict,), False), "maxiter": ((int,), False),
                 "popsize": ((int,), False), "seed": ((int,), False), "tol": (_NUMBER, False)},
    "table": {"document": ((str,), False), "columns": ((list,), True),
              "footer": ((list,), False)},
}


class StudyError(SoftlocoError):
    """A study file (or a study's output folder) is invalid."""


@dataclass(frozen=True)
class Parameter:
    """A varied parameter: its ``name`` (a column of the summary), the ``path`` it sets on the
    target, its explicit ``values`` (a list, possibly empty when a range is given) or its range
    ``low``-``high`` on a ``scale`` ('linear' or 'log'), ``count`` grid points in that range."""

    name: str
    path: str
    values: tuple = ()
    low: float = None
    high: float = None
    count: int = None
    scale: str = "linear"

    def grid(self):
        """The grid values: ``values``, else ``count`` points spanning the range."""
        if self.values:
            return list(self.values)
        return [self.from_unit(k / (self.count - 1)) if self.count > 1 else self.low
                for k in range(self.count)]

    def from_unit(self, u):
        """The value at the fraction ``u`` in [0, 1] of the range (on its scale)."""
        if self.scale == "log":
            return float(math.exp(math.log(self.low) + u * (math.log(self.high)
                                                            - math.log(self.low))))
        return float(self.low + u * (self.high - self.low))


@dataclass(frozen=True)
class Study:
    """A study read from ``source`` (its ``text``): ``name``; ``target``, a
    :class:`~softloco.study.targets.ModelFileTarget` or ``ScenarioTarget``; ``parameters``
    (tuple of :class:`Parameter`); ``design`` (one of :data:`DESIGNS`) with ``samples``,
    ``seed`` and the explicit ``cases`` ((label, {name: value}) pairs); ``collect``, the
    metric names of the summary (all when empty); ``optimize``, the settings of an
    optimisation ({} otherwise); ``table``, how the summary becomes a Markdown table."""

    name: str
    source: str
    text: str
    target: object
    parameters: tuple
    design: str
    samples: int = None
    seed: int = 0
    cases: tuple = ()
    collect: tuple = ()
    optimize: dict = field(default_factory=dict)
    table: dict = field(default_factory=dict)

    def error(self, table, key, value, requirement):
        """A StudyError naming this study's file, ``table`` and ``key``."""
        return study_error(self.source, table, key, value, requirement)


def study_error(source, table, key, value, requirement):
    """``<file>: [table] key = value: requirement`` as a StudyError."""
    where = " ".join(part for part in (f"[{table}]" if table else "", key) if part)
    return field_error(StudyError, f"{source}: {where}", value, requirement)


def suggestion(name, names):
    """' (did you mean ...?)' with the names nearest to ``name``, or ''."""
    close = difflib.get_close_matches(str(name), [str(n) for n in names], n=3, cutoff=0.6)
    return f" (did you mean {' or '.join(map(repr, close))}?)" if close else ""


def load_study(path):
    """Read and check the study file ``path`` (TOML); a target's model file is found relative
    to the study file's folder, or among the shipped model files by its name."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise StudyError(f"{path}: cannot be read ({error})") from None
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise StudyError(f"{path}: not valid TOML ({error})") from None
    return _Reader(str(path), path.parent).read(document, text)


class _Reader:
    """Checks one study document, its errors naming ``source``."""

    def __init__(self, source, folder):
        self.source, self.folder = source, folder

    def error(self, table, key, value, requirement):
        return study_error(self.source, table, key, value, requirement)

    def table(self, value, schema, table):
        """``value`` checked against ``KEYS[schema]``: known keys of the right types, the
        required ones present."""
        keys = KEYS[schema]
        for key, item in value.items():
            if key not in keys:
                raise self.error(table, key, item, f"unknown key{suggestion(key, keys)}; the "
                                                   f"keys: {sorted(keys)}")
            types = keys[key][0]
            if not isinstance(item, types) or isinstance(item, bool) and bool not in types:
                raise self.error(table, key, item,
                                 f"must be {' or '.join(t.__name__ for t in types)}")
        for key, (_, required) in keys.items():
            if required and key not in value:
                raise self.error(table, key, None, "is required")
        return value

    def read(self, document, text):
        from softloco.study.targets import check_first_values, make_target

        self.table(document, "", "")
        if document.get("format", FORMAT) != FORMAT:
            raise self.error("", "format", document["format"], f"must be {FORMAT!r}")
        target = make_target(self.table(document["target"], "target", "target"), self)
        parameters = self.parameters(document["parameters"], target)
        design = self.table(document["design"], "design", "design")
        kind = design["kind"]
        if kind not in DESIGNS:
            raise self.error("design", "kind", kind,
                             f"unknown design{suggestion(kind, DESIGNS)}; one of {list(DESIGNS)}")
        study = Study(
            name=document.get("name", Path(self.source).stem), source=self.source, text=text,
            target=target, parameters=parameters, design=kind, samples=design.get("samples"),
            seed=design.get("seed", 0), cases=self.cases(design, parameters),
            collect=tuple(self.collect(document.get("metrics", {}))),
            optimize=self.optimize(document.get("optimize"), kind),
            table=self.columns(document.get("table", {"columns": []}), parameters))
        self.check_design(study)
        check_first_values(study)
        return study

    def parameters(self, tables, target):
        if not tables:
            raise self.error("", "parameters", tables, "needs at least one [parameters.NAME]")
        out = []
        for name, value in tables.items():
            table = f"parameters.{name}"
            if not isinstance(value, dict):
                raise self.error("parameters", name, value, "must be a table")
            self.table(value, "parameters.<name>", table)
            parameter = Parameter(name, value["path"], tuple(value.get("values", ())),
                                  value.get("low"), value.get("high"), value.get("count"),
                                  value.get("scale", "linear"))
            self.check_parameter(parameter, value, table)
            target.check_path(parameter.path, self.error, table)
            out.append(parameter)
        return tuple(out)

    def check_parameter(self, p, value, table):
        """The values or the range of one parameter: non-empty, low < high, a log range
        positive."""
        if "values" in value and not p.values:
            raise self.error(table, "values", [], "is empty: give at least one value")
        if p.scale not in SCALES:
            raise self.error(table, "scale", p.scale, f"must be one of {list(SCALES)}")
        has_range = p.low is not None or p.high is not None
        if has_range and (p.low is None or p.high is None):
            raise self.error(table, "high" if p.high is None else "low", None,
                             "is required with a range (low and high)")
        if has_range and not p.low < p.high:
            raise self.error(table, "high", p.high, f"empty range: must be > low = {p.low!r}")
        if has_range and p.scale == "log" and p.low <= 0:
            raise self.error(table, "low", p.low, "must be > 0 on a log scale")
        if p.count is not None and (not has_range or p.count < 1):
            raise self.error(table, "count", p.count,
                             "must be >= 1, with a range (low and high)")

    def cases(self, design, parameters):
        """The explicit cases of a list design: (label, {name: value})."""
        names = [p.name for p in parameters]
        out = []
        for k, case in enumerate(design.get("cases", [])):
            table = f"design.cases[{k}]"
            if not isinstance(case, dict):
                raise self.error("design", f"cases[{k}]", case, "must be a table")
            for key, item in case.items():
                if key != "label" and key not in names:
                    raise self.error(table, key, item, f"not a parameter of [parameters]"
                                                       f"{suggestion(key, names)}; the "
                                                       f"parameters: {names}")
            label = case.get("label", f"case {k}")
            out.append((str(label), {key: item for key, item in case.items() if key != "label"}))
        return tuple(out)

    def collect(self, metrics):
        self.table(metrics, "metrics", "metrics")
        names = metrics.get("collect", [])
        for name in names:
            if not isinstance(name, str):
                raise self.error("metrics", "collect", name, "must be metric names (strings)")
        return names

    def optimize(self, value, kind):
        if (value is None) != (kind != "optimize"):
            raise self.error("optimize" if value is not None else "design",
                             "" if value is not None else "kind", kind,
                             "an [optimize] table goes with kind = 'optimize', and only with it")
        if value is None:
            return {}
        self.table(value, "optimize", "optimize")
        if value.get("method", "differential_evolution") != "differential_evolution":
            raise self.error("optimize", "method", value["method"],
                             "must be 'differential_evolution'")
        if not value["targets"]:
            raise self.error("optimize", "targets", {}, "is empty: give metric = target value")
        for table in ("targets", "scales"):
            for name, item in value.get(table, {}).items():
                if not isinstance(item, _NUMBER) or isinstance(item, bool) or (
                        table == "scales" and item <= 0):
                    raise self.error("optimize", f"{table}.{name}", item,
                                     "must be a number" + (" > 0" if table == "scales" else ""))
        return value

    def columns(self, value, parameters):
        """The [table]: its columns tables of value (label, a parameter or a metric), header,
        format and scale."""
        self.table(value, "table", "table")
        for k, column in enumerate(value["columns"]):
            key = f"columns[{k}]"
            if not isinstance(column, dict) or not isinstance(column.get("value"), str) or \
                    not isinstance(column.get("header"), str):
                raise self.error("table", key, column, "must be a table with value and header "
                                                       "strings (and format, scale)")
            unknown = set(column) - {"value", "header", "format", "scale"}
            if unknown:
                raise self.error("table", f"{key}.{sorted(unknown)[0]}", column,
                                 "unknown key; the keys: value, header, format, scale")
            try:
                format(1.0 * column.get("scale", 1.0), column.get("format", ".4g"))
            except (TypeError, ValueError) as error:
                raise self.error("table", key, column, f"bad format or scale ({error})") from None
        return value

    def check_design(self, study):
        """What each design needs of the parameters: values for a grid, ranges for sampling
        and optimisation, cases for a list, a power of 2 samples for Sobol."""
        kind = study.design
        for p in study.parameters:
            table = f"parameters.{p.name}"
            if kind == "grid" and not p.values and p.count is None:
                raise self.error(table, "values", None, "a grid needs values, or low, high "
                                                        "and count")
            if kind in ("random", "lhs", "sobol", "optimize") and p.low is None:
                raise self.error(table, "low", None, f"a {kind} design needs a range (low "
                                                     "and high)")
        if kind == "list" and not study.cases:
            raise self.error("design", "cases", [], "a list design needs [[design.cases]]")
        if kind in ("random", "lhs", "sobol"):
            n = study.samples
            if n is None or n < 1:
                raise self.error("design", "samples", n, f"a {kind} design needs samples >= 1")
            if kind == "sobol" and n & (n - 1):
                raise self.error("design", "samples", n, "a Sobol design needs a power of 2 "
                                                         "(its balance properties)")
