"""Exceptions raised by softloco.

Every error names the offending field and the value it received, so that a user can find the
mistake in a model file or a script without reading softloco's source.
"""


class SoftlocoError(ValueError):
    """Base class of the errors softloco raises for bad input or failed computations."""


class ModelError(SoftlocoError):
    """A model description (builder call, URDF file) is invalid."""


class StateError(SoftlocoError):
    """A state or an input array does not fit the model (shape, value, rigidity)."""


def field_error(cls, field, value, requirement):
    """Build an error of class ``cls`` naming ``field``, its ``value`` and the ``requirement``."""
    text = repr(value)
    if len(text) > 200:
        text = text[:200] + "..."
    return cls(f"{field} = {text}: {requirement}")
