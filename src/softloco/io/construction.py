"""Models as data: the builder calls that made a model (``Model.construction``) described as
JSON, which result files store, and replayed into the same model (docs/result-files.md).

A call's arguments are described as the objects of a model file (:mod:`softloco.io.schema`):
numbers and arrays as they are, an object as ``{"kind": class name, parameter: value...}``
(a joint as the ``ExponentialJoint`` or ``FixedJoint`` of its basis), and replayed through the
model file reader's construction of objects. What no family can build again (a Python
function, an object of unknown arguments) makes the model indescribable.
"""

import dataclasses
from pathlib import Path

import numpy as np

from softloco.errors import ModelError, field_error
from softloco.io.modelfile import Reader
from softloco.io.schema import FAMILIES, family
from softloco.model.builder import ModelBuilder
from softloco.model.joints import Joint

#: the builder methods a description may call
CALLS = ("add_base", "add_body", "add_beam", "add_frame")


def describe_model(model):
    """``{"gravity": [3], "calls": [{"call": method, "arguments": {...}}]}`` of ``model``
    (JSON-serialisable); raises :class:`ModelError` naming what cannot be described."""
    if not model.construction:
        raise field_error(ModelError, "model", model, "was not made by a ModelBuilder: it has "
                                                      "no construction to describe")
    calls = []
    for k, (call, arguments) in enumerate(model.construction):
        if call not in CALLS:
            raise field_error(ModelError, f"construction call {k}", call,
                              f"cannot be described (only {list(CALLS)} can)")
        calls.append({"call": call, "arguments": {
            name: _describe(value, f"{call}(..., {name}=...)") for name, value in arguments.items()
            if value is not None}})
    return {"gravity": np.asarray(model.gravity, dtype=float).tolist(), "calls": calls}


def _describable_kinds():
    return {name for members in FAMILIES for name in family(members)}


def _arguments(value):
    """The constructor arguments of ``value``: a dataclass's fields, or its ``arguments``."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: getattr(value, f.name) for f in dataclasses.fields(value) if f.init}
    arguments = getattr(value, "arguments", None)
    return arguments if isinstance(arguments, dict) else None


def _describe(value, where):
    """The JSON description of one argument ``value`` (``where`` names it in errors)."""
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray | list | tuple):
        return [_describe(item, where) for item in value]
    if isinstance(value, Joint):
        if value.dof == 0:
            return {"kind": "FixedJoint"}
        value = {"kind": "ExponentialJoint", "basis": value.basis, "offset": value.offset,
                 "stiffness": value.stiffness, "damping": value.damping}
        return {key: _describe(item, where) for key, item in value.items()}
    arguments = _arguments(value)
    kind = type(value).__name__
    if arguments is None or kind not in _describable_kinds():
        raise field_error(ModelError, where, value,
                          "cannot be described as data (a Python function, or an object no "
                          "model file family builds)")
    return {"kind": kind, **{name: _describe(item, f"{where}.{name}")
                             for name, item in arguments.items() if item is not None}}


def replay_model(description, source="model description"):
    """The model of a :func:`describe_model` description; errors name ``source``."""
    reader = Reader(source, "", Path("."))
    if not isinstance(description, dict) or not isinstance(description.get("calls"), list):
        raise field_error(ModelError, source, description, "must be a model description")
    builder = reader.call("", "gravity", ModelBuilder, description.get("gravity"))
    for k, entry in enumerate(description["calls"]):
        table = f"calls[{k}]"
        call = entry.get("call") if isinstance(entry, dict) else None
        if call not in CALLS or not isinstance(entry.get("arguments"), dict):
            raise reader.error(table, "call", call, f"must be one of {list(CALLS)} with "
                                                    "its arguments")
        arguments = {name: reader.argument(value, table, name, name)
                     for name, value in entry["arguments"].items()}
        reader.call(table, call, getattr(builder, call), **arguments)
    return reader.call("", "build", builder.build)
