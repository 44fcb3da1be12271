"""A study's summary as a Markdown table, written into a marked region of a document.

The study file's ``[table]`` lists the columns: ``value`` (``"label"``, a parameter's name or
a metric's), ``header``, ``format`` (a Python format spec, ``.4g`` by default) and ``scale``
(a factor applied first, e.g. 1e-6 for MPa); ``footer`` lines (rows not from the study) end
the table. :func:`update_document` replaces what lies
between ``<!-- study:NAME begin -->`` and ``<!-- study:NAME end -->`` in the document and
nothing else.
"""

from pathlib import Path

from softloco.study.records import finite, read_summary
from softloco.study.spec import StudyError


def markers(name):
    return f"<!-- study:{name} begin -->", f"<!-- study:{name} end -->"


def _cell(row, column):
    value = row.get(column["value"])
    if not finite(value):
        return "" if value is None else str(value)
    return format(value * column.get("scale", 1.0), column.get("format", ".4g"))


def table(study, rows):
    """The Markdown table (lines) of the summary ``rows`` with the study's [table] columns;
    a failed case's row says so in its first metric column."""
    columns = study.table["columns"]
    parameters = {"label", *(p.name for p in study.parameters)}
    lines = ["| " + " | ".join(c["header"] for c in columns) + " |",
             "|" + "---|" * len(columns)]
    for row in rows:
        cells = [_cell(row, c) for c in columns]
        if row["status"] != "done":
            first = next((k for k, c in enumerate(columns) if c["value"] not in parameters),
                         len(columns) - 1)
            cells[first:] = [f"failed ({row['error']})"] + [""] * (len(columns) - first - 1)
        lines.append("| " + " | ".join(cells) + " |")
    return lines + [str(line) for line in study.table.get("footer", [])]


def update_document(study, summary, document=None):
    """Rewrite the region of ``document`` (default: the study's ``[table] document``)
    between the study's markers with the table of the summary file ``summary``; returns the
    document's path."""
    if not study.table.get("columns"):
        raise study.error("table", "columns", None, "is required to write a table")
    path = Path(document or study.table.get("document", "docs/reproduction.md"))
    begin, end = markers(study.name)
    text = path.read_text(encoding="utf-8")
    if text.count(begin) != 1 or text.count(end) != 1 or text.index(begin) > text.index(end):
        raise StudyError(f"{path}: needs one '{begin}' line followed by one '{end}' line")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    body = "\n".join(table(study, read_summary(summary)))
    path.write_text(f"{head}{begin}\n{body}\n{end}{tail}", encoding="utf-8")
    return path
