"""Result files: a Trajectory (and a checkpoint of its run) in HDF5; layout in
docs/result-files.md.

Every array is a plain dataset and every text a UTF-8 string, so that any HDF5 tool (h5dump,
HDFView, h5py, MATLAB's h5read) reads the file without softloco.
"""

import json
import os
import re
import stat
import uuid
from datetime import UTC, datetime
from pathlib import Path

import h5py
import numpy as np

from softloco.errors import OutputError, SoftlocoError, field_error
from softloco.integrate.carry import C_SAMPLE
from softloco.integrate.trajectory import SERIES, Statistics, Trajectory
from softloco.validation import as_flag

FORMAT = "softloco-result"
FORMAT_VERSION = 1
_STATISTICS = ("steps", "rejected", "rhs_evaluations", "jacobians", "lu_decompositions",
               "wall_time")
_CARRY = ("anchor", "y", "f", "scalars", "counters", "jac", "sol")
_STRING = h5py.string_dtype()


def save_result(trajectory, path, overwrite=False):
    """Write ``trajectory`` to the HDF5 file ``path`` (replaced atomically); returns the path.

    An existing file at ``path`` is replaced only if it is a softloco result, or if
    ``overwrite``; see :func:`check_output`."""
    return _write(check_output(path, overwrite, field="path"), trajectory, None)


def write_checkpoint(path, trajectory, run):
    """Write ``trajectory`` and the integrator state of ``run`` (a resumable checkpoint); the
    path was checked by :func:`check_output` before the run."""
    return _write(Path(path), trajectory, run)


def check_output(path, overwrite=False, resume=False, field="output"):
    """Return ``path`` as a Path fit for a result file, or raise :class:`OutputError` naming
    ``field``.

    Its folder must exist and be writable. An existing ``path`` must be a regular file holding
    a softloco result: a directory is always refused; a symbolic link, a FIFO, a device or any
    other file only unless ``overwrite``. With ``resume`` the file must exist.
    """
    as_flag(overwrite, "overwrite", OutputError)
    if not isinstance(path, str | os.PathLike) or not str(path):
        raise field_error(OutputError, field, path, "must be a file path (str or Path)")
    path = Path(path)
    folder = path.parent
    if not folder.is_dir():
        raise field_error(OutputError, field, str(path), f"its folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise field_error(OutputError, field, str(path), f"its folder {str(folder)!r} is not writable")
    if not os.path.lexists(path):
        if resume:
            raise field_error(OutputError, field, str(path), "no result file to resume from")
        return path
    kind = _unfit_kind(path)
    if kind == "a directory" or (kind and not overwrite):
        raise field_error(OutputError, field, str(path),
                          f"is {kind}, not a softloco result file"
                          + ("" if kind == "a directory" else "; pass overwrite=True to replace it"))
    return path


def _unfit_kind(path):
    """What the existing ``path`` is if not a softloco result file ("" if it is one)."""
    mode = os.lstat(path).st_mode
    if stat.S_ISLNK(mode):
        return "a symbolic link"
    if stat.S_ISDIR(mode):
        return "a directory"
    if not stat.S_ISREG(mode):
        return "a FIFO, a device or a socket"
    try:
        with h5py.File(path, "r") as f:
            if f.attrs.get("format") == FORMAT:
                return ""
    except Exception:   # noqa: BLE001 (any unreadable file is simply not a result file)
        pass
    return "a file"


def _write(path, trajectory, run):
    """Write to a new temporary file next to ``path``, then rename it onto ``path``; on any
    failure remove the temporary file and raise :class:`OutputError` naming ``output``."""
    temporary = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
    try:
        with h5py.File(temporary, "w-") as f:
            _write_trajectory(f, trajectory)
            if run is not None:
                _write_checkpoint_group(f, run)
        os.replace(temporary, path)
    except Exception as error:
        raise field_error(OutputError, "output", str(path),
                          f"the result file could not be written ({type(error).__name__}: "
                          f"{error})") from error
    finally:
        if os.path.lexists(temporary):
            os.unlink(temporary)
    _remove_stale_temporaries(path)
    return path


def _remove_stale_temporaries(path):
    """Remove the temporary files of ``path`` left by writers that no longer run (kill -9)."""
    pattern = re.compile(rf"\.{re.escape(path.name)}\.(\d+)\.[0-9a-f]{{8}}\.tmp")
    for entry in path.parent.iterdir():
        match = pattern.fullmatch(entry.name)
        if match and not _running(int(match.group(1))):
            entry.unlink(missing_ok=True)


def _running(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:     # exists, owned by another user
        return True
    return True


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
