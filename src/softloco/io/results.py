"""Result files: a Trajectory (and a checkpoint of its run) in HDF5; layout in
docs/result-files.md.

Every array is a plain dataset and every text a fixed-length UTF-8 string (h5py reads bytes),
so that any HDF5 >= 1.10 tool (h5dump, HDFView, h5py, MATLAB's h5read) reads the file without
softloco; metadata and arrays carry checksums, so a corrupted file is refused, not misread.
"""

import json
import numbers
import os
import re
import stat
import uuid
from contextlib import contextmanager
from datetime import UTC, datetime
from pathlib import Path

import h5py
import numpy as np

from softloco.errors import ModelError, OutputError, SoftlocoError, field_error
from softloco.integrate.carry import C_SAMPLE
from softloco.integrate.trajectory import SERIES, Statistics, Trajectory
from softloco.validation import as_flag, check_allocation

FORMAT = "softloco-result"
FORMAT_VERSION = 1
_STATISTICS = ("steps", "rejected", "rhs_evaluations", "jacobians", "lu_decompositions",
               "wall_time")
_CARRY = ("anchor", "y", "f", "scalars", "counters", "jac", "sol")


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
            if _text(f.attrs.get("format", "")) == FORMAT:
                return ""
    except Exception:   # noqa: BLE001 (any unreadable file is simply not a result file)
        pass
    return "a file"


def _write(path, trajectory, run):
    """Write to a new temporary file next to ``path``, then rename it onto ``path``; on any
    failure remove the temporary file and raise :class:`OutputError` naming ``output``.

    The file format is HDF5 1.10's (read by any HDF5 >= 1.10 tool), whose metadata carry
    checksums: a corrupted file is refused by HDF5 instead of being misread."""
    temporary = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
    try:
        with h5py.File(temporary, "w-", libver=("v110", "v110")) as f:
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

    f.attrs["format"] = _fixed(FORMAT)
    f.attrs["format_version"] = FORMAT_VERSION
    f.attrs["softloco_version"] = _fixed(__version__)
    f.attrs["created"] = _fixed(datetime.now(UTC).isoformat(timespec="seconds"))
    f.attrs["status"] = _fixed(trajectory.status)
    f.attrs["message"] = _fixed(trajectory.message)
    series = f.create_group("series")
    for name, (unit, description) in SERIES.items():
        dataset = _dataset(series, name, getattr(trajectory, name))
        dataset.attrs["unit"] = _fixed(unit)
        dataset.attrs["description"] = _fixed(description)
    reports = f.create_group("load_reports")
    for name, array in trajectory.load_reports.items():
        _dataset(reports, name, array)
    _dataset(f, "body_names", _fixed_array(trajectory.body_names))
    _dataset(f, "coordinate_names", _fixed_array(trajectory.coordinate_names))
    _dataset(f, "controller_names", _fixed_array(trajectory.controller_names))
    statistics = f.create_group("statistics")
    for name in _STATISTICS:
        statistics.attrs[name] = getattr(trajectory.statistics, name)
    metadata = {**trajectory.metadata, "model_construction": _construction(trajectory.model)}
    _dataset(f, "metadata", _fixed(json.dumps(metadata, default=_json_default)))
    model = trajectory.metadata.get("model", {})
    if model:
        group = f.create_group("model")
        for body in model["bodies"]:
            entry = group.create_group(body["name"])
            for key, value in body.items():
                if value is not None and key != "name":
                    entry.attrs[key] = _fixed(value) if isinstance(value, str) else value
        group.attrs["gravity"] = model["gravity"]


def _construction(model):
    """The description of ``model``'s construction (:mod:`softloco.io.construction`), or
    ``{"error": why it has none}``."""
    from softloco.io.construction import describe_model

    if model is None:
        return {"error": "the trajectory has no model"}
    try:
        return describe_model(model)
    except ModelError as error:
        return {"error": str(error)}


def _model(metadata, path):
    """The model rebuilt from the result file's description (None if it has none)."""
    from softloco.io.construction import replay_model

    description = metadata.get("model_construction")
    if not isinstance(description, dict) or "error" in description:
        return None
    try:
        return replay_model(description, f"the model described in {path}")
    except ModelError as error:
        raise field_error(SoftlocoError, "path", str(path),
                          f"its model cannot be rebuilt ({error}); load_result(path, "
                          "model=False) reads the trajectory without it") from None


def _fixed(text):
    """``text`` as a fixed-length UTF-8 byte string (stored in the object header, under its
    checksum, unlike variable-length strings)."""
    data = text.encode()
    return np.array(data, dtype=h5py.string_dtype("utf-8", max(len(data), 1)))


def _fixed_array(texts):
    """(n,) fixed-length UTF-8 byte strings."""
    data = [text.encode() for text in texts]
    return np.array(data, dtype=h5py.string_dtype("utf-8", max(map(len, data), default=1) or 1))


def _dataset(group, name, data):
    """A dataset of ``data``, chunked with a Fletcher-32 checksum when it has elements (HDF5
    then refuses flipped bytes in it)."""
    data = np.asarray(data)
    checked = dict(chunks=True, fletcher32=True) if data.ndim and data.size else {}
    return group.create_dataset(name, data=data, **checked)


def _json_default(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)


def _write_checkpoint_group(f, run):
    group = f.create_group("checkpoint")
    group.attrs["fingerprint"] = _fixed(run.fingerprint)
    group.attrs["wall_time"] = run.wall_time
    for name in _CARRY:
        _dataset(group, name, getattr(run.carry, name))


def _open(path):
    """The result file ``path`` opened read-only (its format attribute checked)."""
    if not isinstance(path, str | os.PathLike) or not str(path):
        raise field_error(SoftlocoError, "path", path, "must be a file path (str or Path)")
    path = Path(path)
    if not path.is_file():
        raise field_error(SoftlocoError, "path", str(path), "no such result file (or not a "
                                                           "regular file)")
    try:
        f = h5py.File(path, "r")
    except OSError as error:
        raise field_error(SoftlocoError, "path", str(path), f"not an HDF5 file ({error})") from None
    try:
        with _reading(path):
            if _text(f.attrs.get("format", "")) != FORMAT or \
                    f.attrs.get("format_version") != FORMAT_VERSION:
                raise _fail(path, f"not a {FORMAT} file of version {FORMAT_VERSION}")
    except SoftlocoError:
        f.close()
        raise
    return f


@contextmanager
def _reading(path):
    """Turn any failure to read ``path`` (flipped bytes, a truncated file) into an error
    naming it."""
    try:
        yield
    except SoftlocoError:
        raise
    except Exception as error:
        raise field_error(SoftlocoError, "path", str(path),
                          f"corrupt or unreadable result file ({type(error).__name__}: "
                          f"{error})") from None


def _text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def _fail(path, requirement):
    return field_error(SoftlocoError, "path", str(path), requirement)


def _check_links(group, path, depth=0):
    """Refuse external and soft links, virtual and externally stored datasets, and nesting
    deeper than the layout's (the file is read only through hard links of its own)."""
    if depth > 3:
        raise _fail(path, f"unexpected nesting at {group.name!r}")
    for name in group:
        link = group.get(name, getlink=True)
        if not isinstance(link, h5py.HardLink):
            raise _fail(path, f"{group.name}/{name} is a {type(link).__name__}: only plain "
                              f"datasets and groups are read")
        item = group[name]
        if isinstance(item, h5py.Group):
            _check_links(item, path, depth + 1)
        elif item.is_virtual or item.external:
            raise _fail(path, f"{item.name} is stored outside the file")


def _item(f, name, kind, path):
    item = f.get(name)
    if not isinstance(item, kind):
        raise _fail(path, f"no {kind.__name__.lower()} {name!r}")
    return item


def _strings(f, name, path):
    """The 1-D string dataset ``name`` read as a tuple of str."""
    dataset = _item(f, name, h5py.Dataset, path)
    if dataset.ndim != 1 or h5py.check_string_dtype(dataset.dtype) is None:
        raise _fail(path, f"{name!r} must be a 1-D array of strings")
    check_allocation(dataset.size * max(dataset.dtype.itemsize, 256), "path", str(path),
                     SoftlocoError)
    return tuple(_text(value) for value in dataset[()])


def _series_shapes(ns, nb, nq, nc):
    """Shape of each series of :data:`SERIES` for ns samples, nb bodies, nq coordinates, nc
    controller states."""
    return {"time": (ns,), "base_pose": (ns, 4, 4), "base_twist": (ns, 6),
            "base_acceleration": (ns, 6), "q": (ns, nq), "dq": (ns, nq), "ddq": (ns, nq),
            "joint_torque": (ns, nq), "body_wrench": (ns, nb, 6), "spatial_momentum": (ns, 6),
            "kinetic_energy": (ns,), "potential_energy": (ns,), "elastic_energy": (ns,),
            "controller_state": (ns, nc)}


def _float_datasets(f, path, body_names, coordinate_names, controller_names):
    """The series and load-report datasets, their layout, dtypes and total size checked (a
    file without controller states, of a version that did not record them: an empty one)."""
    series = _item(f, "series", h5py.Group, path)
    reports = _item(f, "load_reports", h5py.Group, path)
    time = _item(series, "time", h5py.Dataset, path)
    ns = time.shape[0] if time.ndim == 1 else -1
    expected = _series_shapes(ns, len(body_names), len(coordinate_names), len(controller_names))
    datasets = {name: _item(series, name, h5py.Dataset, path) for name in SERIES
                if name != "controller_state" or name in series}
    for name, dataset in datasets.items():
        if dataset.shape != expected[name]:
            raise _fail(path, f"series {name!r} has shape {dataset.shape}, expected "
                              f"{expected[name]}")
    for name in reports:
        dataset = _item(reports, name, h5py.Dataset, path)
        if dataset.ndim == 0 or dataset.shape[0] != ns:
            raise _fail(path, f"load report {name!r} has shape {dataset.shape}, expected "
                              f"({ns}, ...)")
        datasets[f"load_reports/{name}"] = dataset
    for name, dataset in datasets.items():
        if dataset.dtype.kind != "f":
            raise _fail(path, f"{name!r} has dtype {dataset.dtype}, expected floats")
    check_allocation(sum(dataset.size * 8 for dataset in datasets.values()), "path", str(path),
                     SoftlocoError)
    return datasets


def _attributes(f, path):
    """Status, message and statistics, checked."""
    status, message = f.attrs.get("status"), f.attrs.get("message")
    if not isinstance(status, str | bytes) or not isinstance(message, str | bytes):
        raise _fail(path, "the status and message attributes must be strings")
    statistics = _item(f, "statistics", h5py.Group, path).attrs
    values = {name: statistics.get(name) for name in _STATISTICS}
    bad = [name for name, value in values.items()
           if not isinstance(value, numbers.Real | np.number) or np.ndim(value) != 0]
    if bad:
        raise _fail(path, f"statistics {bad} must be numbers")
    return _text(status), _text(message), Statistics(**{name: value.item() if hasattr(
        value, "item") else value for name, value in values.items()})


def load_result(path, model=True):
    """Read the :class:`~softloco.integrate.Trajectory` stored in the HDF5 file ``path``.

    With ``model`` (default), ``trajectory.model`` is the run's model rebuilt from the
    description of its construction the file stores (None when the model could not be
    described: a beam with a Python function for a profile); a description that cannot be
    replayed is an error (``model=False`` then reads the rest).

    The layout, shapes, dtypes and the size of every dataset are checked before any array is
    read (a declared size above :data:`softloco.validation.MEMORY_LIMIT` is refused), and the
    arrays must be finite (a run keeps only its finite samples); external
    or soft links and externally stored datasets are refused; nothing in the file is executed
    (the metadata is JSON). Every failure is a :class:`SoftlocoError` naming ``path``.
    """
    with _open(path) as f, _reading(path):
        _check_links(f, path)
        body_names = _strings(f, "body_names", path)
        coordinate_names = _strings(f, "coordinate_names", path)
        controller_names = _strings(f, "controller_names", path) if "controller_names" in f \
            else ()
        datasets = _float_datasets(f, path, body_names, coordinate_names, controller_names)
        status, message, statistics = _attributes(f, path)
        metadata = _item(f, "metadata", h5py.Dataset, path)
        if metadata.shape != () or h5py.check_string_dtype(metadata.dtype) is None:
            raise _fail(path, "'metadata' must be one string")
        check_allocation(metadata.dtype.itemsize, "path", str(path), SoftlocoError)
        metadata = json.loads(_text(metadata[()]))
        if not isinstance(metadata, dict):
            raise _fail(path, "'metadata' must be a JSON object")
        arrays = {name: dataset[()].astype(float, copy=False) for name, dataset in datasets.items()}
        bad = [name for name, array in arrays.items() if not np.all(np.isfinite(array))]
        if bad:     # a run keeps only the finite samples before a divergence
            raise _fail(path, f"{bad} hold non-finite values (a corrupt file)")
        arrays.setdefault("controller_state", np.zeros((len(arrays["time"]), 0)))
        return Trajectory(
            **{name: arrays[name] for name in SERIES},
            load_reports={name.split("/", 1)[1]: array for name, array in arrays.items()
                          if name.startswith("load_reports/")},
            statistics=statistics, status=status, message=message, metadata=metadata,
            body_names=body_names, coordinate_names=coordinate_names,
            controller_names=controller_names, model=_model(metadata, path) if model else None)


def read_checkpoint(path, run):
    """Load the checkpoint in ``path`` into ``run`` (a fresh run of the same call), its
    fingerprint, the shapes and dtypes of its arrays and its sample count checked."""
    trajectory = load_result(path, model=False)
    with _open(path) as f, _reading(path):
        if "checkpoint" not in f:
            raise field_error(SoftlocoError, "resume", str(path), "the file has no checkpoint")
        group = _item(f, "checkpoint", h5py.Group, path)
        if _text(group.attrs.get("fingerprint", "")) != run.fingerprint:
            raise field_error(SoftlocoError, "resume", str(path),
                              "the checkpoint is of another run (model, laws, initial state or "
                              "settings differ)")
        arrays = {name: _item(group, name, h5py.Dataset, path) for name in _CARRY}
        for name, dataset in arrays.items():
            target = getattr(run.carry, name)
            if dataset.shape != target.shape or dataset.dtype.kind != target.dtype.kind:
                raise _fail(path, f"checkpoint {name!r} has shape {dataset.shape} and dtype "
                                  f"{dataset.dtype}, expected {target.shape}, {target.dtype}")
        for name, dataset in arrays.items():
            getattr(run.carry, name)[...] = dataset[()]
        run.wall_time = float(group.attrs.get("wall_time", 0.0))
    k = len(trajectory)
    if k > run.samples.times.size or not np.array_equal(trajectory.time,
                                                        run.samples.times[:k]):
        raise field_error(SoftlocoError, "resume", str(path),
                          "the file's sample times are not this run's")
    if run.carry.counters[C_SAMPLE] > k:
        raise field_error(SoftlocoError, "resume", str(path),
                          f"inconsistent checkpoint: its integrator is past sample "
                          f"{run.carry.counters[C_SAMPLE]} but the file keeps {k} samples")
    for name in run.records._fields:
        getattr(run.records, name)[:k] = getattr(trajectory, name)
    run.samples.pose[:k] = trajectory.base_pose
    run.samples.y[:k, 6:12] = trajectory.base_twist
    if trajectory.controller_names != run.controller_names:
        raise _fail(path, f"the checkpoint's controller states {trajectory.controller_names} "
                          f"are not this run's {run.controller_names}")
    run.samples.y[:k, run.controller_start:] = trajectory.controller_state
    run.reports = {name: list(array) for name, array in trajectory.load_reports.items()}
    run.reported = k
