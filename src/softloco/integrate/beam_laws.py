"""Whole-beam laws: one strain component imposed along a geometrically exact beam.

The paper's eq. 5, ``xi(X) = xi_d(X)``, used "to control the time law of shape variations":
keyed by a beam's name in ``simulate(motions=...)``, a law gives the strain deviation
``q(X, t) = xi - xi_rest`` (1/m for the curvatures and the twist, dimensionless for stretch and
shear; for a straight beam the curvature itself) of one strain component. Strain components
(docs/physics.md#conventions): ``"stretch"`` 0, ``"shear_n"`` 1, ``"shear_a"`` 2, ``"twist"``
3 (K1), ``"bending_n"`` 4 (K2, about n), ``"bending_a"`` 5 (K3, about a: the fish's lateral
bending).

A geometrically exact beam holds the strain at its joints' nodes ``X_k``
(``BeamLayout.joint_abscissae``: ``k h``, and ``l`` for a tip joint); each joint coordinate
stands for the mean strain of its node's interval (``[X_k - h/2, X_k + h/2]``, whose midpoint
is the node, except the root node at a clamp, ``[0, h/2]``, and a tip joint, ``[l - h/2, l]``).
A law is evaluated at the nodes and expands into one time law per joint coordinate (a
:class:`~softloco.integrate.laws.Harmonic` or a
:class:`~softloco.integrate.laws.Tabulated`), compiled and evaluated like any other.
The driven component must be free (``Beam(strains=...)``); a multi-DoF strain joint is imposed
as a whole, so a 3-D beam takes a list of laws, one per free component.
"""

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import BSpline, CubicSpline

from softloco.bodies.beam import STRAIN_NAMES
from softloco.errors import ModelError, field_error
from softloco.integrate.laws import BeamLaw, BeamTorqueLaw, Harmonic, Tabulated, TorqueProfile
from softloco.validation import as_number


def _component(value):
    """The strain component index 0-5 of a name of :data:`STRAIN_NAMES` or an index."""
    if isinstance(value, str) and value in STRAIN_NAMES:
        return STRAIN_NAMES.index(value)
    if isinstance(value, int | np.integer) and not isinstance(value, bool) and 0 <= value < 6:
        return int(value)
    raise field_error(ModelError, "component", value,
                      f"must be a strain component, one of {list(STRAIN_NAMES)} or 0-5")


def _increasing(values, field):
    """A strictly increasing finite 1-D array of >= 2 numbers."""
    array = np.asarray(values, dtype=float)
    if array.ndim != 1 or array.size < 2 or not np.all(np.isfinite(array)) \
            or not np.all(np.diff(array) > 0):
        raise field_error(ModelError, field, values,
                          "must be a strictly increasing 1-D array of >= 2 finite numbers")
    return array


def _covering(abscissae, layout, field):
    """Check that ``abscissae`` (m) span the beam of ``layout``, [0, l]."""
    length = layout.beam.length
    if abscissae[0] > 0.0 or abscissae[-1] < length * (1.0 - 1e-12):
        raise field_error(ModelError, field, abscissae.tolist(),
                          f"must span the beam {layout.name!r}, [0, {length:g}] m")


def _joint_coordinates(model, layout, component, field):
    """``[(coordinate in q, node X (m)), ...]`` of ``component`` at every strain joint."""
    free = np.flatnonzero(layout.beam.free_strains)
    if component not in free:
        raise field_error(ModelError, field, STRAIN_NAMES[component],
                          f"is not a free strain of the beam {layout.name!r}, whose free "
                          f"strains are {[STRAIN_NAMES[c] for c in free]}")
    offset = int(np.flatnonzero(free == component)[0])
    return [(model.joint_slice(name).start + offset, X)
            for name, X in zip(layout.joint_names, layout.joint_abscissae, strict=True)]


@dataclass(frozen=True)
class PolynomialEnvelope:
    """``A(X) = sum_i coefficients[i] X^i``, X in m (``coefficients[i]`` in 1/m^(i+1))."""

    coefficients: tuple

    def __post_init__(self):
        array = np.asarray(self.coefficients, dtype=float)
        if array.ndim != 1 or array.size == 0 or not np.all(np.isfinite(array)):
            raise field_error(ModelError, "coefficients", self.coefficients,
                              "must be 1 or more finite numbers, lowest power first")
        object.__setattr__(self, "coefficients", tuple(array.tolist()))

    def at(self, X, layout, field):
        """A at the abscissae X (n,) m of the beam of ``layout``."""
        return np.polynomial.polynomial.polyval(X, self.coefficients)


@dataclass(frozen=True)
class TabulatedEnvelope:
    """``A(X)`` interpolated linearly between ``values`` (1/m) at ``abscissae`` (m), which must
    span the beam."""

    abscissae: tuple
    values: tuple

    def __post_init__(self):
        abscissae = _increasing(self.abscissae, "abscissae")
        values = np.asarray(self.values, dtype=float)
        if values.shape != abscissae.shape or not np.all(np.isfinite(values)):
            raise field_error(ModelError, "values", self.values,
                              f"must be {abscissae.size} finite numbers, one per abscissa")
        object.__setattr__(self, "abscissae", tuple(abscissae.tolist()))
        object.__setattr__(self, "values", tuple(values.tolist()))

    def at(self, X, layout, field):
        _covering(np.asarray(self.abscissae), layout, f"{field} envelope abscissae")
        return np.interp(X, self.abscissae, self.values)


@dataclass(frozen=True)
class BSplineEnvelope:
    """``A(X)``, a clamped cubic B-spline over the beam [0, l] with ``coefficients`` (n >= 4
    control values, first and last the end values) on n - 2 evenly spaced knots: PyElastica's
    beta spline of its MuscleTorques (``_bspline``), X scaled by the beam's length."""

    coefficients: tuple

    def __post_init__(self):
        array = np.asarray(self.coefficients, dtype=float)
        if array.ndim != 1 or array.size < 4 or not np.all(np.isfinite(array)):
            raise field_error(ModelError, "coefficients", self.coefficients,
                              "must be 4 or more finite numbers (the spline's control values)")
        object.__setattr__(self, "coefficients", tuple(array.tolist()))

    def at(self, X, layout, field):
        n, length = len(self.coefficients), layout.beam.length
        knots = np.concatenate([np.zeros(3), np.linspace(0.0, length, n - 2),
                                np.full(3, length)])
        return BSpline(knots, np.asarray(self.coefficients), 3, extrapolate=False)(X)


def _envelope(amplitude):
    """An envelope object from a number (uniform) or an envelope."""
    if isinstance(amplitude, PolynomialEnvelope | TabulatedEnvelope | BSplineEnvelope):
        return amplitude
    return PolynomialEnvelope((as_number(amplitude, "amplitude", ModelError),))


class CurvatureWave(BeamLaw):
    """A travelling strain wave (shape control, eq. 5), by default of the bending about a::

        q(X, t) = A(X) s(t) sin(2 pi (X / wavelength - frequency t)) + offset

    travelling towards the tip (increasing X) for ``frequency > 0``, with the quintic ramp
    ``s`` of :class:`~softloco.integrate.laws.Harmonic` (zero position, velocity and
    acceleration at t = 0; the offset is not ramped).

    Parameters
    ----------
    amplitude : float, PolynomialEnvelope or TabulatedEnvelope
        The envelope A(X), 1/m for curvatures (a number: uniform).
    frequency : float           Hz.
    wavelength : float          m (> 0).
    component : str or int      the strain component driven (default ``"bending_a"``, K3).
    offset : float              1/m, constant along the beam.
    ramp : float                duration of the ramp, s (>= 0; 0: none).
    """

    def __init__(self, amplitude, frequency, wavelength, component="bending_a", offset=0.0,
                 ramp=0.0):
        self.amplitude = _envelope(amplitude)
        self.frequency = as_number(frequency, "frequency", ModelError)
        self.wavelength = as_number(wavelength, "wavelength", ModelError, minimum=0.0)
        self.component = STRAIN_NAMES[_component(component)]
        self.offset = as_number(offset, "offset", ModelError)
        self.ramp = as_number(ramp, "ramp", ModelError, minimum=0.0, inclusive=True)

    def joint_laws(self, model, layout, field):
        """One :class:`Harmonic` per joint: ``A(X_k) s(t) cos(2 pi f t + pi/2 - 2 pi X_k /
        wavelength) + offset``, which is the wave at the node X_k."""
        pairs = _joint_coordinates(model, layout, STRAIN_NAMES.index(self.component), field)
        X = np.array([x for _, x in pairs])
        amplitude = self.amplitude.at(X, layout, field)
        return [(dof, Harmonic(a, self.frequency, 0.5 * math.pi - 2.0 * math.pi * x
                               / self.wavelength, self.offset, self.ramp))
                for (dof, x), a in zip(pairs, amplitude, strict=True)]

    def describe(self):
        return {"law": "CurvatureWave", "amplitude": vars(self.amplitude),
                "frequency": self.frequency, "wavelength": self.wavelength,
                "component": self.component, "offset": self.offset, "ramp": self.ramp}


class TabulatedStrainField(BeamLaw):
    """A strain field sampled on a grid: ``values[i, j]`` = q(abscissae[i], times[j]).

    Interpolated at the joints' nodes in X (``interpolation``: ``"linear"`` or ``"cubic"``,
    a not-a-knot spline), then by a C2 cubic spline in t (``bc_type``, ``periodic`` as
    :class:`~softloco.integrate.laws.Tabulated`, which also holds the end values outside
    ``[times[0], times[-1]]``). Both interpolations are linear in the samples, so this is the
    tensor-product interpolant evaluated at the nodes.

    Parameters
    ----------
    abscissae : (nX,) m          strictly increasing, spanning the beam [0, l].
    times : (nt,) s              strictly increasing.
    values : (nX, nt)            1/m for curvatures and twist, dimensionless otherwise.
    component : str or int       the strain component (default ``"bending_a"``).
    """

    def __init__(self, abscissae, times, values, component="bending_a", interpolation="linear",
                 bc_type="not-a-knot", periodic=False):
        self.abscissae = _increasing(abscissae, "abscissae")
        self.times = _increasing(times, "times")
        self.values = np.asarray(values, dtype=float)
        if self.values.shape != (self.abscissae.size, self.times.size) \
                or not np.all(np.isfinite(self.values)):
            raise field_error(ModelError, "values", values, f"must be finite numbers of shape "
                              f"({self.abscissae.size}, {self.times.size}) (abscissae, times)")
        if interpolation not in ("linear", "cubic"):
            raise field_error(ModelError, "interpolation", interpolation,
                              "must be 'linear' or 'cubic' (in X)")
        self.component = STRAIN_NAMES[_component(component)]
        self.interpolation, self.bc_type, self.periodic = interpolation, bc_type, periodic
        Tabulated(self.times, self.values[0], bc_type, periodic)   # bad end conditions fail here

    def joint_laws(self, model, layout, field):
        """One :class:`Tabulated` per joint through the field interpolated at its node."""
        _covering(self.abscissae, layout, f"{field} abscissae")
        pairs = _joint_coordinates(model, layout, STRAIN_NAMES.index(self.component), field)
        X = np.array([x for _, x in pairs])
        if self.interpolation == "cubic":
            rows = CubicSpline(self.abscissae, self.values, axis=0)(X)
        else:
            rows = np.stack([np.interp(X, self.abscissae, column) for column in self.values.T],
                            axis=1)
        return [(dof, Tabulated(self.times, row, self.bc_type, self.periodic))
                for (dof, _), row in zip(pairs, rows, strict=True)]


class TorqueWave(BeamTorqueLaw):
    """A travelling wave of muscle torque along a beam (PyElastica's MuscleTorques), keyed by
    the beam's name in ``torques``: the couple (N m) between the segments at the node X,
    about the driven strain axis (default a, the lateral bending),

        tau(X, t) = r(t) A(sigma) sin(2 pi frequency t - 2 pi sigma / wavelength + phase),

    ``sigma = X`` or, with ``from_tip``, ``sigma = l - X`` (PyElastica counts its spline and
    wave from the rod's last node), and the linear ramp ``r(t) = min(1, t / ramp)`` (1 if
    ``ramp = 0``). At the strain joint of node X_k standing for the length L_k the generalized
    force on the strain coordinate (the mean curvature, 1/m) is ``tau(X_k, t) L_k``; a
    PyElastica couple +T on element k and -T on element k-1 is this torque at node k.

    Parameters
    ----------
    amplitude : float or envelope    A (N m): a number (uniform), a BSplineEnvelope (the beta
                                     spline), a PolynomialEnvelope or a TabulatedEnvelope, of
                                     sigma (m).
    frequency : float                Hz (PyElastica: 1 / period).
    wavelength : float               m (> 0; PyElastica: 2 pi / wave_number).
    phase : float                    rad.
    ramp : float                     s (>= 0).
    from_tip : bool                  measure sigma from the tip (X = l).
    component : str or int           the strain component driven (default ``"bending_a"``).
    """

    def __init__(self, amplitude, frequency, wavelength, phase=0.0, ramp=0.0, from_tip=False,
                 component="bending_a"):
        self.amplitude = _envelope(amplitude)
        self.frequency = as_number(frequency, "frequency", ModelError)
        self.wavelength = as_number(wavelength, "wavelength", ModelError, minimum=0.0)
        self.phase = as_number(phase, "phase", ModelError)
        self.ramp = as_number(ramp, "ramp", ModelError, minimum=0.0, inclusive=True)
        if not isinstance(from_tip, bool):
            raise field_error(ModelError, "from_tip", from_tip, "must be true or false")
        self.from_tip = from_tip
        self.component = STRAIN_NAMES[_component(component)]

    def joint_torques(self, model, layout, field):
        """Per strain joint: the torque profile ``tau(X_k, t) L_k``, a :class:`Harmonic` with
        a linear ramp."""
        pairs = _joint_coordinates(model, layout, STRAIN_NAMES.index(self.component), field)
        X = np.array([x for _, x in pairs])
        sigma = layout.beam.length - X if self.from_tip else X
        amplitude = self.amplitude.at(sigma, layout, field) * np.array(layout.joint_lengths)
        return [(dof, TorqueProfile(Harmonic(a, self.frequency, self.phase - 0.5 * math.pi
                                             - 2.0 * math.pi * s / self.wavelength,
                                             ramp=self.ramp, ramp_shape="linear")))
                for (dof, _), a, s in zip(pairs, amplitude, sigma, strict=True)]

    def describe(self):
        return {"law": "TorqueWave", "amplitude": vars(self.amplitude),
                "frequency": self.frequency, "wavelength": self.wavelength, "phase": self.phase,
                "ramp": self.ramp, "from_tip": self.from_tip, "component": self.component}
