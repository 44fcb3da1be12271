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


class DynamicsError(SoftlocoError):
    """The equations of motion cannot be solved at this state."""


class SingularInertiaError(DynamicsError):
    """A joint-space inertia ``D = S^T M^A S`` (or the reference body's articulated inertia) is
    singular or indefinite: the bodies beyond that joint give it no inertia along some of its
    degrees of freedom (a massless body, a joint axis along which nothing moves).

    Raised by the compiled kernels with the body index and the smallest Cholesky pivot relative
    to its diagonal entry; :meth:`for_model` names the joint.
    """

    def __init__(self, body, pivot_ratio, message=None):
        super().__init__(message or f"body {body}: joint-space inertia not positive definite "
                                    f"(relative pivot {pivot_ratio:.3g})")
        self.body, self.pivot_ratio = body, pivot_ratio

    def for_model(self, model):
        """The same error, its message naming the joint (or the reference body) of ``model``."""
        body = self.body
        if body == 0:
            what = f"the reference body {model.body_names[0]!r}: its articulated inertia"
        else:
            what = (f"joint {model.joint_name_of_body(body)!r} (body {model.body_names[body]!r}): "
                    "its joint-space inertia S^T M^A S")
        return SingularInertiaError(
            body, self.pivot_ratio,
            f"{what} is singular or indefinite (relative Cholesky pivot {self.pivot_ratio:.3g}): "
            "the bodies it moves have no inertia along some of its degrees of freedom")


class FlowDomainError(SoftlocoError):
    """A compiled ambient flow was asked for a point or a time outside its domain.

    Raised by :func:`softloco.loads.flows.flow_into` with ``flow``, the row of the flow table it
    was asked to evaluate (also when the domain that excludes the request is that of a gridded
    fill flow of the row); ``point``, the index of the point outside the grid's box, or -1 when
    it is the time ``t`` (s) that is outside the grid's times; and ``time`` t. Callers that know
    the flows name them in their own message.
    """

    def __init__(self, flow, point, time, message=None):
        if point < 0:
            default = f"flow {flow}: t = {time:g} s is outside the grid's times"
        else:
            default = (f"flow {flow}: point {point} is outside the grid's box (t = {time:g} s) and "
                       "no fill flow covers it")
        super().__init__(message or default)
        self.flow, self.point, self.time = flow, point, time


class OutputError(SoftlocoError):
    """A result file cannot be written (or the ``output`` path is unfit for one).

    ``trajectory`` holds the result that could not be saved (None when the path was refused
    before the run).
    """

    trajectory = None
