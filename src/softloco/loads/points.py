"""Point loads: loads as compiled per-point functions over a model's material points.

A point load (:class:`PointLoad`: ``ElongatedBodyHydrodynamics``, ``ResistiveDrag``,
``QuasiSteadyAerodynamics``, ``TipLoad``, ``DistributedLoad``, ``GroundContact``) acts on the
material points of one or several bodies or beams (:mod:`softloco.model.points`). At each
point it is a function of the point's kinematics
(:class:`~softloco.dynamics.points.PointMotion`), of the ambient flow there
(:func:`softloco.loads.flows.flow_into`) and of constant parameters; it returns a wrench
density and an added inertia density in the point frame, which
:func:`softloco.dynamics.points.project_point_loads` integrates onto the bodies and modes.

Compiled form. The loads of a run are rows of one :class:`LoadTable`; ``simulate`` evaluates
it inside its compiled step loop (:func:`point_load_densities`, no Python call). A load's
Python methods (``wrenches``, ``report``) run the very same compiled functions on a one-load
table, so there is one implementation of each load.

A load kind is a code (``LOAD_*``) and a compiled per-point function of this module's
dispatcher; its parameters are ``scalars`` (per load) and ``coef`` and ``added`` rows (per point:
its quadrature points, then its end point if the set has one).
"""

from dataclasses import dataclass
from typing import NamedTuple

import numba
import numpy as np

from softloco._numba_cache import opaque
from softloco.dynamics.points import (
    new_point_motion,
    point_kinematics,
    project_point_loads,
)
from softloco.errors import FlowDomainError, ModelError, StateError, field_error
from softloco.loads.flows import compilable, empty_flow_table, flow_into, flow_table
from softloco.loads.kernels import (
    WORK_ROWS,
    aerodynamic_density,
    contact_density,
    drag_density,
    hydrodynamic_density,
    wake_wrench,
    wrench_density,
)

LOAD_HYDRODYNAMICS, LOAD_DRAG, LOAD_AERODYNAMICS, LOAD_WRENCH, LOAD_CONTACT = 0, 1, 2, 3, 4
#: columns of LoadTable.scalars and LoadTable.coef
SCALAR_COLUMNS, COEF_COLUMNS = 12, 8


class LoadTable(NamedTuple):
    """The point loads of a run, nl rows (one per load and point set), in flat arrays.

    kind : (nl,) int64          ``LOAD_*`` code.
    first, count : (nl,) int64  the set's quadrature points in the PointTable.
    end : (nl,) int64           its end point, -1 without.
    flow : (nl,) int64          row of ``flows``; FLUID_AT_REST (-1), or FLOW_GIVEN (-2): a
                                Python flow, evaluated by the caller into the scratch arrays.
    row : (nl,) int64           first row of ``coef`` and ``added`` (count rows, then the end).
    moving : (nl,) int64        1 if the set's points are on a modal body (their added inertia
                                is projected at every evaluation), 0 if fixed on a body.
    scalars : (nl, 12)          per-load parameters (meaning per kind).
    coef : (nrows, 8)           per-point parameters.
    added : (nrows, 6, 6)       per-point added inertia density, point frame (constant).
    static_added : (nb, 6, 6)   the added inertia of the points fixed on rigid bodies and beam
                                segments, projected once (body frames): it does not change.
    flows : FlowTable           the flows the loads see.
    """

    kind: np.ndarray
    first: np.ndarray
    count: np.ndarray
    end: np.ndarray
    flow: np.ndarray
    row: np.ndarray
    moving: np.ndarray
    scalars: np.ndarray
    coef: np.ndarray
    added: np.ndarray
    static_added: np.ndarray
    flows: tuple


@dataclass(frozen=True)
class LoadRows:
    """What one load contributes on one point set: its ``kind``, the ``points``
    (CompiledPointSet), the ``flow`` (a compilable AmbientFlow or None), ``scalars`` (12,),
    ``coef`` (rows, 8) and ``added`` (rows, 6, 6), rows = points' count (+1 with an end)."""

    kind: int
    points: object
    flow: object
    scalars: np.ndarray
    coef: np.ndarray
    added: np.ndarray


#: LoadTable.flow of a fluid at rest, and of a flow the caller evaluates (a Python flow)
FLUID_AT_REST, FLOW_GIVEN = -1, -2


def _flows(rows):
    """The distinct compilable flows of ``rows`` (LoadRows) in order of first use, and each
    row's index into them (FLUID_AT_REST, or FLOW_GIVEN for a flow only Python evaluates)."""
    flows, index, rows_flow = [], {}, []
    for entry in rows:
        if entry.flow is None:
            rows_flow.append(FLUID_AT_REST)
        elif not compilable(entry.flow):
            rows_flow.append(FLOW_GIVEN)
        else:
            if id(entry.flow) not in index:
                index[id(entry.flow)] = len(flows)
                flows.append(entry.flow)
            rows_flow.append(index[id(entry.flow)])
    return flows, rows_flow


def load_table(model, rows):
    """The :class:`LoadTable` of a sequence of :class:`LoadRows` on ``model``."""
    flows, flow = _flows(rows)
    kind, first, count, end, start = [], [], [], [], []
    moving = [int(np.any(model.modal_index[model.point_table.body[entry.points.first:
                                                                 entry.points.first
                                                                 + entry.points.count], 0]))
              for entry in rows]
    total = 0
    for entry in rows:
        kind.append(entry.kind)
        first.append(entry.points.first)
        count.append(entry.points.count)
        end.append(entry.points.end)
        start.append(total)
        total += entry.coef.shape[0]

    def stacked(arrays, shape):
        return np.concatenate(arrays) if arrays else np.zeros((0, *shape))

    ints = [np.array(values, dtype=np.int64)
            for values in (kind, first, count, end, flow, start, moving)]
    return LoadTable(
        *ints,
        np.array([entry.scalars for entry in rows], dtype=float).reshape(
            len(rows), SCALAR_COLUMNS),
        stacked([entry.coef for entry in rows], (COEF_COLUMNS,)),
        stacked([entry.added for entry in rows], (6, 6)),
        static_added_inertia(model, rows),
        flow_table(flows) if flows else empty_flow_table(),
    )


def static_added_inertia(model, rows):
    """(nb, 6, 6): the added inertia densities of ``rows`` (LoadRows) at the points fixed on
    rigid bodies and beam segments, integrated once onto their bodies (body frames)."""
    points = model.point_table
    NE = points.shapes.shape[3]
    motion = new_point_motion(points)                 # at rest: the local poses of the points
    scratch = new_point_scratch(points.body.shape[0])
    for entry in rows:
        first, n = entry.points.first, entry.points.count
        scratch.added[first:first + n] += entry.added[:n]
    scratch.added[model.modal_index[points.body, 0] > 0] = 0.0
    added = np.zeros((model.nb, 6, 6))
    project_point_loads(points, model.modal_index, motion, scratch.density, scratch.added, False,
                        np.zeros((model.nb, 6)), added, np.zeros(model.nv),
                        np.zeros((model.nb, NE, 6 + NE)))
    return added


class PointScratch(NamedTuple):
    """Per-point work arrays of one evaluation of the loads (np points).

    positions (np, 3), velocity (np, 3), gradient (np, 3, 3), rate (np, 3): the flow at the
    points, world axes; density (np, 6), added (np, 6, 6): summed over the loads, point frames;
    info (np, 4): what a load reports per point (aerodynamics: angle of attack, lift and drag
    per unit span; ground contact: penetration, normal force density, axial and lateral slip).
    """

    positions: np.ndarray
    velocity: np.ndarray
    gradient: np.ndarray
    rate: np.ndarray
    density: np.ndarray
    added: np.ndarray
    info: np.ndarray


@numba.njit(cache=True)
def new_point_scratch(n):
    """A :class:`PointScratch` for n points."""
    return PointScratch(np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3, 3)), np.zeros((n, 3)),
                        np.zeros((n, 6)), np.zeros((n, 6, 6)), np.zeros((n, 4)))


# ---------------------------------------------------------------------------------------------
# The compiled evaluation of a LoadTable
# ---------------------------------------------------------------------------------------------

@numba.njit(cache=True)
def _flow_at_points(flows, f, motion, first, n, scratch, t, flow_given):
    """The flow row f at the n points from ``first`` into the scratch arrays (zero at rest;
    left as the caller wrote them for FLOW_GIVEN, or for every row if ``flow_given``)."""
    stop = first + n
    if f == FLOW_GIVEN or flow_given:
        return
    if f == FLUID_AT_REST:
        scratch.velocity[first:stop] = 0.0
        scratch.gradient[first:stop] = 0.0
        scratch.rate[first:stop] = 0.0
        return
    for i in range(first, stop):
        for a in range(3):
            scratch.positions[i, a] = motion.pose[i, a, 3]
    flow_into(flows, f, scratch.positions[first:stop], t, scratch.velocity[first:stop],
              scratch.gradient[first:stop], scratch.rate[first:stop])


@numba.njit(cache=True)
def point_load_densities(loads, motion, t, gravity, scratch, flow_given):
    """Sum every load of ``loads`` (LoadTable) into ``scratch.density`` (np, 6) and
    ``scratch.added`` (np, 6, 6) (point frames), at time t (s), points moving as ``motion``,
    ``gravity`` (3,) world (the model's). ``flow_given``: the scratch's ambient flow (velocity,
    gradient, rate) is already the flow at these points' positions at t, written by an
    evaluation at the same positions (the Jacobian's velocity columns), and is not sampled
    again."""
    # the fields are read once: a NamedTuple field read in a loop costs a reference count
    density, added_density, info = scratch.density, scratch.added, scratch.info
    velocity, gradient, rate = scratch.velocity, scratch.gradient, scratch.rate
    pose, twist = motion.pose, motion.twist
    coef, added, moving = loads.coef, loads.added, loads.moving
    density[:] = 0.0
    for load in range(loads.kind.shape[0]):
        if moving[load]:     # elsewhere it stays zero: only moving loads write added densities
            first = loads.first[load]
            added_density[first:first + loads.count[load] + (loads.end[load] >= 0)] = 0.0
    out = np.empty(6)
    work = np.empty((WORK_ROWS, 3))
    vectors = np.empty((3, 6))
    buoyancy = np.empty(3)
    for load in range(loads.kind.shape[0]):
        kind, first, count, end = (loads.kind[load], loads.first[load], loads.count[load],
                                   loads.end[load])
        row, scalars = loads.row[load], loads.scalars[load]
        n = count + (1 if end >= 0 else 0)       # the end point follows the set's points
        for a in range(3):
            buoyancy[a] = gravity[a] * scalars[1]
        _flow_at_points(loads.flows, loads.flow[load], motion, first, n, scratch, t, flow_given)
        for k in range(n):
            i, c = first + k, row + k
            if kind == LOAD_HYDRODYNAMICS:
                if k == count:
                    if scalars[0] == 0.0:        # no wake
                        continue
                    wake_wrench(i, c, pose, twist, coef, velocity, out)
                else:
                    hydrodynamic_density(i, c, pose, twist, coef, velocity, gradient, rate,
                                         buoyancy, out)
            elif kind == LOAD_DRAG:
                if k == count:
                    continue
                drag_density(i, c, pose, twist, coef, velocity, out)
            elif kind == LOAD_WRENCH:
                wrench_density(i, c, pose, coef, scalars[0] != 0.0, out)
            elif kind == LOAD_CONTACT:
                if k == count:
                    continue
                contact_density(i, c, pose, twist, coef, scalars, out, info)
            else:
                if k == count:
                    continue
                aerodynamic_density(i, c, pose, twist, coef, scalars, velocity, added, work,
                                    vectors, out, info)
            for a in range(6):
                density[i, a] += out[a]
            if moving[load]:            # fixed points: in LoadTable.static_added once for all
                for a in range(6):
                    for b in range(6):
                        added_density[i, a, b] += added[c, a, b]


@numba.njit(cache=True)
def evaluate_point_loads(loads, points, modal_index, gravity, t, body_poses, body_twists, q, dq,
                         motion, scratch, wrench, added_body, force, added_modal, flow_given):
    """Point kinematics, loads and projection in one call: writes the bodies' ``wrench``
    (nb, 6), ``added_body`` (nb, 6, 6), the modal ``force`` (nv,) and ``added_modal``
    (nb, NE, 6 + NE) of :func:`~softloco.dynamics.points.project_point_loads`
    (``flow_given`` as :func:`point_load_densities`)."""
    point_kinematics(points, modal_index, body_poses, body_twists, q, dq, motion)
    loads_onto_bodies(loads, points, modal_index, gravity, t, motion, scratch, wrench,
                      added_body, force, added_modal, flow_given)


@numba.njit(cache=True)
def loads_onto_bodies(loads, points, modal_index, gravity, t, motion, scratch, wrench,
                      added_body, force, added_modal, flow_given):
    """The loads' densities at points moving as ``motion``, projected onto the bodies and
    modes (outputs as :func:`evaluate_point_loads`), the static added inertia included
    (``flow_given`` as :func:`point_load_densities`)."""
    point_load_densities(loads, motion, t, gravity, scratch, flow_given)
    project_point_loads(points, modal_index, motion, scratch.density, scratch.added,
                        opaque(True), wrench, added_body, force, added_modal)  # (as from Python)
    static = loads.static_added
    for j in range(static.shape[0]):    # a loop: the array expression took 2.5 us more (fish)
        for r in range(6):
            for c in range(6):
                added_body[j, r, c] += static[j, r, c]


# ---------------------------------------------------------------------------------------------
# The Python side
# ---------------------------------------------------------------------------------------------

class PointLoad:
    """Base class of the compiled point loads.

    Subclasses implement ``rows(model) -> list of LoadRows`` (checked, constant per model).
    The base class gives the loads interface (``wrenches``) and per-point values for the
    reports, through the compiled functions ``simulate`` uses.
    """

    def rows(self, model):
        raise NotImplementedError

    def _compiled(self, model):
        """``(LoadTable, rows)`` of this load alone on ``model``, built once per model."""
        entry = self._entry(model)
        return entry[1], entry[2]

    def _entry(self, model):
        """``(model, LoadTable, rows, motion, scratch)`` of this load on ``model`` (built once
        per model; the model is kept, so its id stays unique)."""
        cache = self.__dict__.setdefault("_tables", {})
        entry = cache.get(id(model))
        if entry is None or entry[0] is not model:
            rows = self.rows(model)
            points = model.point_table
            entry = (model, load_table(model, rows), rows, new_point_motion(points),
                     new_point_scratch(points.body.shape[0]))
            cache[id(model)] = entry
        return entry

    def evaluate(self, t, model, poses, body_twists, q, dq):
        """This load alone at one state: ``(motion, scratch, wrench, added, force, modal)``:
        the points' :class:`PointMotion`, the :class:`PointScratch` (per-point densities), and
        the projections (see :func:`evaluate_point_loads`). ``motion`` and ``scratch`` are the
        load's work arrays for this model: the next evaluation overwrites them (copy what must
        be kept)."""
        _, table, rows, motion, scratch = self._entry(model)
        points = model.point_table
        NE = points.shapes.shape[3]
        out = (np.zeros((model.nb, 6)), np.zeros((model.nb, 6, 6)), np.zeros(model.nv),
               np.zeros((model.nb, NE, 6 + NE)))
        t = float(t)
        state = tuple(np.ascontiguousarray(array, dtype=float)
                      for array in (poses, body_twists, q, dq))
        gravity = np.asarray(model.gravity, dtype=float)
        point_kinematics(points, model.modal_index, *state, motion)
        for entry, first, count, end, flow in zip(rows, table.first, table.count, table.end,
                                                   table.flow, strict=True):
            if flow == FLOW_GIVEN:
                _python_flow_into(entry, motion, first, count + (end >= 0), t, scratch)
        try:
            loads_onto_bodies(table, points, model.modal_index, gravity, t, motion, scratch,
                              *out, False)
        except FlowDomainError as error:
            raise flow_domain_error(error, rows) from None
        return (motion, scratch, *out)

    def wrenches(self, t, model, poses, body_twists, q, dq):
        """The loads interface: ``(external_wrench (nb, 6), added_inertia (nb, 6, 6),
        generalized_force (nv,), added_modal_inertia (nb, NE, 6 + NE))``, body frames; None
        for the added inertias of a load that has none, and for the modal parts of a load on
        no modal body."""
        table, _ = self._compiled(model)
        _, _, wrench, added, force, modal = self.evaluate(t, model, poses, body_twists, q, dq)
        inertia, on_modes = bool(table.added.any()), bool(table.moving.any())
        return (wrench, added if inertia else None, force if on_modes else None,
                modal if inertia and on_modes else None)


def _python_flow_into(entry, motion, first, n, t, scratch):
    """Evaluate the Python flow of ``entry`` (LoadRows) at its n points from ``first`` into the
    scratch arrays (shapes checked: a StateError names the flow)."""
    sample = entry.flow.evaluate(motion.pose[first:first + n, :3, 3].copy(), t)
    parts = (np.asarray(sample.velocity, dtype=float), np.asarray(sample.gradient, dtype=float),
             np.asarray(sample.time_derivative, dtype=float))
    shapes = ((n, 3), (n, 3, 3), (n, 3))
    if tuple(part.shape for part in parts) != shapes:
        raise field_error(StateError, f"flow sample of {type(entry.flow).__name__}",
                          tuple(part.shape for part in parts), f"must have shapes {shapes}")
    stop = first + n
    scratch.velocity[first:stop], scratch.gradient[first:stop], scratch.rate[first:stop] = parts


def compile_point_loads(model, loads):
    """Split ``loads`` into the :class:`LoadTable` of its point loads with compilable flows,
    the tuple of the others (Python loads, called through the slow path) and the table's
    :class:`LoadRows` (for :func:`flow_domain_error`)."""
    rows, python = [], []
    for load in loads:
        own = load._compiled(model)[1] if isinstance(load, PointLoad) else None
        if own is not None and all(entry.flow is None or compilable(entry.flow)
                                   for entry in own):
            rows.extend(own)
        else:
            python.append(load)
    return load_table(model, rows), tuple(python), tuple(rows)


def flow_domain_error(error, rows):
    """A :class:`ModelError` naming the body whose points left the domain of a flow, from the
    :class:`FlowDomainError` ``error`` raised by the compiled loads of ``rows``."""
    flows, flow = _flows(rows)
    entry = next(entry for entry, f in zip(rows, flow, strict=True) if f == error.flow)
    where = (f"the time t = {error.time:.9g} s is outside its times" if error.point < 0 else
             f"material point {error.point} of {entry.points.name!r} is outside its domain at "
             f"t = {error.time:.9g} s")
    return field_error(ModelError, f"flow of the load on {entry.points.name!r}",
                       type(flows[error.flow]).__name__,
                       f"{where} (a GriddedFlow needs fill= to cover the whole motion)")


@numba.njit(cache=True)
def resultant(motion, density, weight, first, n, origin):
    """World force (3,) and moment (3,) about ``origin`` (3,) of the densities (np, 6) (point
    frames) integrated with ``weight`` over the n points from ``first``, and their power
    ``sum w F . eta`` (W) in the points' motion."""
    force, moment = np.zeros(3), np.zeros(3)
    power = 0.0
    pose, twist = motion.pose, motion.twist
    f = np.empty(3)
    arm = np.empty(3)
    for i in range(first, first + n):
        w = weight[i]
        for a in range(3):
            f[a] = 0.0
            for b in range(3):
                f[a] += w * pose[i, a, b] * density[i, b]
                moment[a] += w * pose[i, a, b] * density[i, 3 + b]
            force[a] += f[a]
            arm[a] = pose[i, a, 3] - origin[a]
        moment[0] += arm[1] * f[2] - arm[2] * f[1]
        moment[1] += arm[2] * f[0] - arm[0] * f[2]
        moment[2] += arm[0] * f[1] - arm[1] * f[0]
        for a in range(6):
            power += w * density[i, a] * twist[i, a]
    return force, moment, power


def point_set_of(model, name, field, kinds=("rigid", "beam", "modal")):
    """The CompiledPointSet ``name`` of ``model`` (ModelError naming ``field`` if it has no
    points or points of another kind)."""
    points = model.point_set(name, field)
    if points.points.kind not in kinds:
        raise field_error(ModelError, field, name,
                          f"its points are {points.points.kind!r}; this load needs {list(kinds)}")
    return points


def rest_definiteness(model, rows, field, value, what):
    """Refuse rows whose constant added inertia makes a rigid body or beam segment's inertia
    indefinite (ModelError naming ``field`` = ``value``; ``what`` says why)."""
    added = static_added_inertia(model, rows)
    for j in range(model.nb):
        if model.modal_index[j, 0] > 0 or not added[j].any():
            continue
        total = model.body_inertia[j] + added[j]
        if np.linalg.eigvalsh(0.5 * (total + total.T))[0] <= 0.0:
            raise field_error(ModelError, field, value,
                              f"makes the inertia of body {model.body_names[j]!r} indefinite: "
                              f"{what}")
