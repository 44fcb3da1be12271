"""A study's output folder: one result file and one record per case, and the summary table.

Layout of ``out``: ``study.toml`` (the study file as run) and ``study.json`` (its
fingerprint: a folder holds the cases of one study only), ``cases/<id>.h5`` (the case's result
file, written by the worker that ran it), ``cases/<id>.json`` (its record: values, status,
metrics, or error and traceback; written when the case finishes, atomically: a record on disk
is whole), ``summary.csv`` (one row per case, rewritten atomically after each case from the records,
and again whenever the study runs: not synced to the disk, unlike the records).
"""

import csv
import hashlib
import json
import math
import os
from dataclasses import asdict
from pathlib import Path

from softloco.study.spec import StudyError
from softloco.validation import number_or_text

#: the summary's columns before the parameters and after the metrics
HEAD = ("id", "label", "status")
TAIL = ("elapsed_s", "attempts", "worker", "error")


def _atomic_write(path, text, durable=True):
    """Write ``text`` to ``path`` through a temporary file and a rename (never half a file);
    ``durable``: on the disk before the rename (fsync, about 5 ms)."""
    temporary = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(temporary, "w", encoding="utf-8", newline="") as f:
        f.write(text)
        if durable:
            f.flush()
            os.fsync(f.fileno())
    os.replace(temporary, path)


def fingerprint(study):
    """SHA-256 of what fixes a study's cases: its target, parameters, design and
    optimisation (not its name, metrics or table)."""
    target = asdict(study.target)
    target.pop("document", None)
    content = {"target": target, "parameters": [asdict(p) for p in study.parameters],
               "design": [study.design, study.samples, study.seed, study.cases],
               "optimize": study.optimize}
    return hashlib.sha256(json.dumps(content, sort_keys=True, default=str).encode()).hexdigest()


class Store:
    """The output folder ``out`` of ``study``: :meth:`save` a case's record, :attr:`records`
    {id: record}, :meth:`write_summary`."""

    def __init__(self, study, out):
        self.study, self.out = study, Path(out)
        self.cases = self.out / "cases"
        try:
            self.cases.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise StudyError(f"{out}: the output folder cannot be created ({error.strerror})") from None
        stamp = self.out / "study.json"
        current = fingerprint(study)
        if stamp.exists():
            previous = json.loads(stamp.read_text()).get("fingerprint")
            if previous != current:
                raise StudyError(f"{out}: holds the cases of another study (its target, "
                                 "parameters or design differ); choose another output folder")
        else:
            _atomic_write(stamp, json.dumps({"study": study.name, "fingerprint": current}))
            _atomic_write(self.out / "study.toml", study.text)
        self.records = {}
        for path in sorted(self.cases.glob("*.json")):
            record = json.loads(path.read_text())
            self.records[record["id"]] = record

    def result_path(self, case):
        return self.cases / f"{case.id}.h5"

    def finished(self, case, rerun_failed=False):
        """Whether ``case`` has a record with the same values (done, or failed unless
        ``rerun_failed``)."""
        record = self.records.get(case.id)
        if record is None or record["values"] != _plain(case.values):
            return False
        return record["status"] == "done" or not rerun_failed

    def save(self, case, outcome):
        """Record ``case``'s ``outcome`` (status, metrics, error, traceback, elapsed_s, worker)
        and rewrite the summary."""
        previous = self.records.get(case.id, {})
        record = {"id": case.id, "label": case.label, "values": _plain(case.values), **outcome,
                  "attempts": previous.get("attempts", 0) + 1}
        _atomic_write(self.cases / f"{case.id}.json",
                      json.dumps(record, indent=1, default=_json_number))
        self.records[case.id] = record
        self.write_summary()
        return record

    def metric_names(self):
        """The summary's metric columns: the study's ``collect``, else every metric of the
        records (first seen first)."""
        if self.study.collect:
            return list(self.study.collect)
        names = {}
        for record in self.records.values():
            names.update(dict.fromkeys(record.get("metrics") or {}))
        return list(names)

    def rows(self):
        """The summary rows ({column: value}) sorted by case id."""
        metrics = self.metric_names()
        out = []
        for case_id in sorted(self.records):
            record = self.records[case_id]
            values = record["metrics"] or {}
            row = {key: record.get(key) for key in HEAD}
            row.update({p.name: record["values"].get(p.name) for p in self.study.parameters})
            row.update({name: values.get(name) for name in metrics})
            row.update({key: record.get(key) for key in TAIL})
            out.append(row)
        return out

    def write_summary(self):
        """``summary.csv``: one row per recorded case (the error's first line for a failed
        one), written atomically."""
        columns = [*HEAD, *(p.name for p in self.study.parameters), *self.metric_names(), *TAIL]
        lines = _CsvText()
        writer = csv.DictWriter(lines, columns)
        writer.writeheader()
        for row in self.rows():
            if row["error"]:
                row["error"] = str(row["error"]).splitlines()[0]
            writer.writerow(row)
        _atomic_write(self.out / "summary.csv", lines.text, durable=False)  # the records' view


class _CsvText:
    """A text sink for :mod:`csv`."""

    def __init__(self):
        self.text = ""

    def write(self, text):
        self.text += text


def _plain(values):
    """``values`` as JSON reads them back (tuples become lists)."""
    return json.loads(json.dumps(values, default=_json_number))


def _json_number(value):
    if hasattr(value, "item"):
        return value.item()
    raise TypeError(f"not JSON data: {value!r}")


def read_summary(path):
    """The rows of a ``summary.csv`` ({column: value}, numbers as floats where they parse)."""
    with open(path, newline="", encoding="utf-8") as f:
        return [{key: number_or_text(value) for key, value in row.items()} for row in csv.DictReader(f)]


def finite(value):
    """Whether ``value`` is a finite number."""
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
