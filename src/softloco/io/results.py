"""Result files: a Trajectory (and a checkpoint of its run) in HDF5; layout in
docs/result-files.md.

Every array is a plain dataset and every text a UTF-8 string, so that any HDF5 tool (h5dump,
HDFView, h5py, MATLAB's h5read) reads the file without softloco.
"""

import json
import os
from datetime import UTC, datetime
from pathlib import Path

import h5py
import numpy as np

from softloco.errors import SoftlocoError, field_error
from softloco.integrate.carry import C_SAMPLE
from softloco.integrate.trajectory import SERIES, Statistics, Trajectory

FORMAT = "softloco-result"
FORMAT_VERSION = 1
_STATISTICS = ("steps", "rejected", "rhs_evaluations", "jacobians", "lu_decompositions",
               "wall_time")
_CARRY = ("anchor", "y", "f", "scalars", "counters", "jac", "sol")
_STRING = h5py.string_dtype()


def save_result(trajectory, path):
    """Write ``trajectory`` to the HDF5 file ``path`` (replaced atomically); returns the path."""
    return _write(path, trajectory, None)


def write_checkpoint(path, trajectory, run):
    """Write ``trajectory`` and the integrator state of ``run`` (a resumable checkpoint)."""
    return _write(path, trajectory, run)


def _write(path, trajectory, run):
    path = Path(path)
    temporary = path.with_name(path.name + ".tmp")
    with h5py.File(temporary, "w") as f:
        _write_trajectory(f, trajectory)
        if run is not None:
            _write_checkpoint_group(f, run)
    os.replace(temporary, path)
    return path


def _write_trajectory(f, trajectory):
    from softloco import __version__

    f.attrs["format"] = FORMAT
    f.attrs["format_version"] = FORMAT_VERSION
    f.attrs["softloco_version"] = __version__
    f.attrs["created"] = datetime.now(UTC).isoformat(timespec="seconds")
    f.attrs["status"] = trajectory.status
    f.attrs["message"] = trajectory.message
    series = f.create_group("series")
    for name, (unit, description) in SERIES.items():
        dataset = series.create_dataset(name, data=getattr(trajectory, name))
        dataset.attrs["unit"] = unit
        dataset.attrs["description"] = description
    reports = f.create_group("load_reports")
    for name, array in trajectory.load_reports.items():
        reports.create_dataset(name, data=np.asarray(array))
    f.create_dataset("body_names", data=list(trajectory.body_names), dtype=_STRING)
    f.create_dataset("coordinate_names", data=list(trajectory.coordinate_names), dtype=_STRING)
    statistics = f.create_group("statistics")
    for name in _STATISTICS:
        statistics.attrs[name] = getattr(trajectory.statistics, name)
    f.create_dataset("metadata", data=json.dumps(trajectory.metadata, default=_json_default),
                     dtype=_STRING)
    model = trajectory.metadata.get("model", {})
    if model:
        group = f.create_group("model")
        for body in model["bodies"]:
            entry = group.create_group(body["name"])
            for key, value in body.items():
                if value is not None and key != "name":
                    entry.attrs[key] = value
        group.attrs["gravity"] = model["gravity"]


def _json_default(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)


def _write_checkpoint_group(f, run):
    group = f.create_group("checkpoint")
    group.attrs["fingerprint"] = run.fingerprint
    group.attrs["wall_time"] = run.wall_time
    for name in _CARRY:
        group.create_dataset(name, data=getattr(run.carry, name))


def _open(path):
    path = Path(path)
    if not path.is_file():
        raise field_error(SoftlocoError, "path", str(path), "no such result file")
    try:
        f = h5py.File(path, "r")
    except OSError as error:
        raise field_error(SoftlocoError, "path", str(path), f"not an HDF5 file ({error})") from None
    if f.attrs.get("format") != FORMAT:
        f.close()
        raise field_error(SoftlocoError, "path", str(path), f"not a {FORMAT} file")
    return f


def _text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def load_result(path):
    """Read the :class:`~softloco.integrate.Trajectory` stored in the HDF5 file ``path``."""
    with _open(path) as f:
        series = {name: f["series"][name][()] for name in SERIES}
        return Trajectory(
            **series,
            load_reports={name: f["load_reports"][name][()] for name in f["load_reports"]},
            statistics=Statistics(**{name: f["statistics"].attrs[name].item()
                                     for name in _STATISTICS}),
            status=_text(f.attrs["status"]), message=_text(f.attrs["message"]),
            metadata=json.loads(_text(f["metadata"][()])),
            body_names=tuple(_text(name) for name in f["body_names"][()]),
            coordinate_names=tuple(_text(name) for name in f["coordinate_names"][()]),
        )


def read_checkpoint(path, run):
    """Load the checkpoint in ``path`` into ``run`` (a fresh run of the same call)."""
    trajectory = load_result(path)
    with _open(path) as f:
        if "checkpoint" not in f:
            raise field_error(SoftlocoError, "resume", str(path), "the file has no checkpoint")
        group = f["checkpoint"]
        if _text(group.attrs["fingerprint"]) != run.fingerprint:
            raise field_error(SoftlocoError, "resume", str(path),
                              "the checkpoint is of another run (model, laws, initial state or "
                              "settings differ)")
        for name in _CARRY:
            getattr(run.carry, name)[...] = group[name][()]
        run.wall_time = float(group.attrs["wall_time"])
    k = len(trajectory)
    if run.carry.counters[C_SAMPLE] > k:
        raise field_error(SoftlocoError, "resume", str(path),
                          f"inconsistent checkpoint: its integrator is past sample "
                          f"{run.carry.counters[C_SAMPLE]} but the file keeps {k} samples")
    for name in run.records._fields:
        getattr(run.records, name)[:k] = getattr(trajectory, name)
    run.samples.pose[:k] = trajectory.base_pose
    run.samples.y[:k, 6:12] = trajectory.base_twist
    run.reports = {name: list(array) for name, array in trajectory.load_reports.items()}
    run.reported = k
