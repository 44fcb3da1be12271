"""Time series read from CSV files, for the tabulated joint laws (``Tabulated.from_csv``)."""

import csv
from pathlib import Path

import numpy as np

from softloco.errors import ModelError, field_error


def read_time_series(path, column, time_column=None):
    """Times (m,) s and values (m,) of column ``column`` of the CSV file ``path``.

    The file's first non-blank row names its columns; every other non-blank row holds one number
    per column. ``time_column`` (default: the first column) holds the times, strictly
    increasing. Errors (:class:`~softloco.errors.ModelError`) name the file, the column and,
    for a bad cell, its line.
    """
    path = Path(path)
    rows = _rows(path)
    header = [name.strip() for name in rows[0][1]] if rows else []
    if len(header) < 2:
        raise field_error(ModelError, "path", str(path), "must start with a header row naming "
                          "a time column and at least one value column")
    time_column = header[0] if time_column is None else time_column
    for field, name in (("time_column", time_column), ("column", column)):
        if name not in header:
            raise field_error(ModelError, field, name,
                              f"is not a column of {str(path)!r}; its columns are {header}")
    times = _column(path, rows, header, time_column)
    values = _column(path, rows, header, column)
    decreasing = np.flatnonzero(np.diff(times) <= 0)
    if times.size < 2 or decreasing.size:
        where = f" (line {rows[decreasing[0] + 2][0]})" if decreasing.size else ""
        raise field_error(ModelError, "time_column", time_column,
                          f"the times of {str(path)!r} must be at least 2 and strictly "
                          f"increasing{where}")
    return times, values


def _rows(path):
    """The non-blank rows of the CSV file ``path`` as ``(line number, cells)`` pairs."""
    try:
        with path.open(newline="") as stream:
            return [(line, row) for line, row in enumerate(csv.reader(stream), start=1) if row]
    except OSError as error:
        raise field_error(ModelError, "path", str(path),
                          f"cannot be read as a CSV time series ({error.strerror})") from None
    except (UnicodeDecodeError, csv.Error) as error:
        raise field_error(ModelError, "path", str(path), f"is not a CSV text file ({error})") \
            from None


def _column(path, rows, header, name):
    """The numbers (m,) of column ``name`` in the data rows ``rows[1:]`` of the file ``path``."""
    index = header.index(name)
    values = np.empty(len(rows) - 1)
    for k, (line, row) in enumerate(rows[1:]):
        cell = row[index] if index < len(row) else None
        try:
            values[k] = float(cell)
        except (TypeError, ValueError):
            values[k] = np.nan
        if not np.isfinite(values[k]):
            raise field_error(ModelError, f"column {name!r} of {str(path)!r}, line {line}", cell,
                              "must be a finite number")
    return values
