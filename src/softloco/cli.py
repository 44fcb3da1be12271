"""The ``softloco`` command line."""

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

# softloco itself is imported lazily, after the arguments are parsed (fast --help)


def _demo(args):
    from softloco.scenarios.floating_chain import run

    start = time.perf_counter()
    model, trajectory = run(duration=args.duration, dt=args.dt)
    elapsed = time.perf_counter() - start
    times, momentum = trajectory.time, trajectory.spatial_momentum
    energy = trajectory.kinetic_energy
    drift = np.abs(momentum - momentum[0]).max(axis=0)
    scale = np.abs(momentum[0]).max()
    stats = trajectory.statistics
    print(f"floating chain: {model.nb} bodies, {model.nv} joints, {stats.steps} RK4 steps "
          f"of {args.dt:g} s in {elapsed:.2f} s (integration {stats.wall_time:.3f} s)")
    print(f"  spatial momentum drift (max |h(t) - h(0)| / max |h(0)|): {drift.max() / scale:.3e}")
    print(f"  kinetic energy drift (max |E(t) - E(0)| / E(0)):          "
          f"{np.abs(energy - energy[0]).max() / energy[0]:.3e}")
    if args.no_plots:
        return 0
    out = _output_folder(args)
    from softloco.viz.invariants import plot_invariants

    path = plot_invariants(times, momentum, energy, out / "floating_chain_invariants.png")
    print(f"  figure written to {path}")
    return 0


def _write_outputs(run, name, args, figures):
    """Result file, metrics JSON and (unless ``--no-plots``) what ``figures(run, out)`` writes
    of a run into ``args.out``; returns the paths."""
    out = Path(args.out)
    written = [out / f"{name}.h5"]      # written by the run itself
    metrics = out / f"{name}_metrics.json"
    _check_plain_file(metrics, args.overwrite)
    metrics.write_text(json.dumps(strict_json(run.metrics), indent=2, allow_nan=False) + "\n")
    written.append(metrics)
    if not args.no_plots:
        written += figures(run, out)
    return written


def _scenario_figures(viz, name, args):
    """The figures and (unless ``--no-animation``) the animation of a scenario's ``viz``."""
    def figures(run, out):
        written = viz.write_figures(run, out)
        if not args.no_animation:
            written.append(viz.animate(run, out / f"{name}_animation"))
        return written

    return figures


def _report(title, run, written):
    print(title)
    width = max(len(k) for k in run.metrics)
    for key, value in run.metrics.items():
        shown = f"{value:.6g}" if isinstance(value, float) else value
        print(f"  {key:<{width}}  {shown}")
    if run.trajectory.status != "completed":
        print(f"  run {run.trajectory.status}: {run.trajectory.message}")
    print("written:")
    for path in written:
        print(f"  {path}")


def strict_json(value):
    """``value`` (nested dicts, lists, numbers) fit for strict JSON: NaN and inf become None
    (``null``: undefined), NumPy scalars and arrays Python numbers and lists."""
    if isinstance(value, dict):
        return {str(key): strict_json(item) for key, item in value.items()}
    if isinstance(value, list | tuple | np.ndarray):
        return [strict_json(item) for item in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _check_plain_file(path, overwrite):
    """Refuse to write through a link, into a FIFO or a device, unless ``overwrite``."""
    from softloco.errors import SoftlocoError, field_error

    if os.path.lexists(path) and not overwrite and (path.is_symlink() or not path.is_file()):
        raise field_error(SoftlocoError, "--out", str(path),
                          "is a link, a folder, a FIFO or a device, not a file to replace; "
                          "pass --overwrite to replace it")


def _output_folder(args):
    """The output folder ``--out``, created if needed."""
    from softloco.errors import SoftlocoError, field_error

    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise field_error(SoftlocoError, "--out", args.out,
                          f"the folder cannot be created ({error.strerror})") from None
    return out


def _result_file(args, name):
    """The HDF5 result path in the output folder (created); a diverged run still writes it."""
    return _output_folder(args) / f"{name}.h5"


def _hover_control(args):
    """The :class:`~softloco.scenarios.mav_control.HoverControl` of the options, None with
    ``--open-loop``."""
    from softloco.errors import SoftlocoError, field_error
    from softloco.scenarios.mav_control import HoverControl
    from softloco.validation import number_or_text

    if args.open_loop:
        return None
    if args.tethered:
        raise field_error(SoftlocoError, "--tethered", True, "holds the body still: use it "
                          "with --open-loop (the controller flies a free body)")
    gains = {name: [number_or_text(v) for v in getattr(args, name)]
             for name in ("altitude_gains", "pitch_gains", "roll_gains")
             if getattr(args, name) is not None}
    return HoverControl(pitch=math.radians(args.pitch), climb=args.climb, **gains)


def _run_mav(args):
    from softloco.scenarios import mav_control, mav_hovering
    from softloco.viz import mav as viz

    control = _hover_control(args)
    parameters = args.parameters or ("calibrated" if control is None else "controlled")
    cycles = args.cycles or (10 if control is None else 25)
    run = mav_hovering.run(parameters=parameters, duration=args.duration, cycles=cycles,
                           wing_model=args.wing_model, segments=args.segments,
                           coefficients=args.coefficients, rotational=args.rotational,
                           added_mass=args.added_mass, tethered=args.tethered,
                           method=args.method, rtol=args.rtol, atol=args.atol,
                           output=_result_file(args, "mav_hovering"), overwrite=args.overwrite,
                           control=control)
    written = _write_outputs(run, "mav_hovering", args, _scenario_figures(viz, "mav_hovering", args))
    mode = "open loop" if control is None else "hover controller"
    _report(f"mav-hovering ({run.parameters.name} parameters, {args.wing_model} wings, {mode}): "
            f"{run.trajectory.time[-1]:.3f} s simulated in {run.trajectory.statistics.wall_time:.2f} s",
            run, written)
    if control is not None:
        print(mav_control.headline(run.metrics))
    return 0 if run.trajectory.status == "completed" else 1


def _run_fish(args):
    from dataclasses import replace

    from softloco.scenarios import dead_fish_kvs
    from softloco.viz import fish as viz

    parameters = replace(dead_fish_kvs.FishParameters(), core_radius=args.core_radius,
                         phase=args.phase)
    run = dead_fish_kvs.run(parameters, duration=args.duration, periods=args.periods,
                            vortices=not args.no_vortices, segments=args.segments,
                            gauss_points=args.gauss_points, wake=not args.no_wake,
                            flow_couple=args.flow_couple, drag=args.drag, method=args.method,
                            rtol=args.rtol, atol=args.atol,
                            output=_result_file(args, "dead_fish_kvs"), overwrite=args.overwrite)
    written = _write_outputs(run, "dead_fish_kvs", args,
                             _scenario_figures(viz, "dead_fish_kvs", args))
    flow = "uniform stream (control)" if args.no_vortices else "Karman vortex street"
    _report(f"dead-fish-kvs ({args.segments} segments, {flow}): {run.trajectory.time[-1]:.3f} s "
            f"simulated in {run.trajectory.statistics.wall_time:.2f} s", run, written)
    return 0 if run.trajectory.status == "completed" else 1


def _run_eel(args):
    from softloco.scenarios import eel_swimming
    from softloco.viz import eel as viz

    parameters = eel_swimming.EelParameters(amplitude=args.amplitude, wavelength=args.wavelength,
                                            frequency=args.frequency)
    run = eel_swimming.run(parameters, duration=args.duration, cycles=args.cycles,
                           segments=args.segments, gauss_points=args.gauss_points,
                           drag=not args.no_drag,
                           friction_coefficient=args.friction_coefficient,
                           form_coefficient=args.form_coefficient, flow_couple=args.flow_couple,
                           method=args.method, rtol=args.rtol, atol=args.atol,
                           output=_result_file(args, "eel_swimming"), overwrite=args.overwrite)
    written = _write_outputs(run, "eel_swimming", args,
                             _scenario_figures(viz, "eel_swimming", args))
    _report(f"eel-swimming ({args.segments} segments, {'no' if args.no_drag else 'with'} "
            f"resistive drag): {run.trajectory.time[-1]:.3f} s simulated in "
            f"{run.trajectory.statistics.wall_time:.2f} s", run, written)
    return 0 if run.trajectory.status == "completed" else 1


def _run_snake(args):
    from softloco.scenarios import continuum_snake
    from softloco.viz import snake as viz

    duration = args.duration if args.duration is not None else args.periods * continuum_snake.PERIOD
    steps = ({"dt": args.dt} if args.method in ("rk4", "verlet")
             else {"rtol": args.rtol, "atol": args.atol})
    run = continuum_snake.run(duration=duration, method=args.method, **steps,
                              output=_result_file(args, "continuum_snake"),
                              overwrite=args.overwrite)
    written = _write_outputs(run, "continuum_snake", args,
                             _scenario_figures(viz, "continuum_snake", args))
    _report(f"continuum-snake: {run.trajectory.time[-1]:.3f} s simulated in "
            f"{run.trajectory.statistics.wall_time:.2f} s", run, written)
    return 0 if run.trajectory.status == "completed" else 1


def _add_eel_command(scenarios):
    eel = scenarios.add_parser(
        "eel-swimming", help="an eel-like robot swimming from rest by an imposed curvature wave",
        description="Active anguilliform swimming (eq. 5 shape control): a 0.3 m geometrically "
                    "exact eel (Kern and Koumoutsakos 2006 body) driven by the curvature of "
                    "Carling et al. 1998's midline, under elongated-body hydrodynamics "
                    "(eqs. 43-48) and resistive drag in still water, from rest "
                    "(docs/eel-swimming.md).")
    eel.add_argument("--cycles", type=float, default=12, help="tail-beat cycles (default 12)")
    eel.add_argument("--segments", type=int, default=30, help="beam segments (default 30)")
    eel.add_argument("--gauss-points", type=int, default=4, help="Gauss points per segment (default 4)")
    eel.add_argument("--amplitude", type=float, default=0.125,
                     help="nominal tail amplitude H / L of the wave (default 0.125, Carling's)")
    eel.add_argument("--wavelength", type=float, default=0.3, help="wavelength, m (default 0.3 = L)")
    eel.add_argument("--frequency", type=float, default=2.0, help="tail-beat frequency, Hz (default 2)")
    eel.add_argument("--no-drag", action="store_true",
                     help="ideal fluid: no skin friction and form drag (the straight swimmer "
                          "then turns away after some ten cycles)")
    eel.add_argument("--friction-coefficient", type=float, default=0.01,
                     help="skin-friction coefficient C_f (default 0.01)")
    eel.add_argument("--form-coefficient", type=float, default=1.0,
                     help="cross-flow drag coefficient C_D (default 1)")
    eel.add_argument("--flow-couple", default="derived", choices=("derived", "none"),
                     help="the couple of eq. 48 (see docs/physics.md)")
    _common_run_options(eel, "eel-swimming", 1e-6, "radau")
    eel.set_defaults(handler=_run_eel)


def _add_snake_command(scenarios):
    snake = scenarios.add_parser(
        "continuum-snake", help="PyElastica's continuum snake on an anisotropic frictional plane",
        description="A 1 m soft rod on the ground driven by a travelling wave of muscle torque, "
                    "with anisotropic Coulomb friction (the shipped continuum-snake.toml; "
                    "docs/contact.md compares it with PyElastica).")
    snake.add_argument("--periods", type=float, default=11.01,
                       help="torque-wave periods to simulate (2 s each, default 11.01)")
    snake.add_argument("--dt", type=float, default=1.75e-4,
                       help="step of verlet and rk4, s (default 1.75e-4; other methods adapt "
                            "theirs)")
    _common_run_options(snake, "continuum-snake", 1e-5, "verlet")
    snake.set_defaults(handler=_run_snake)


def _model_file(args):
    """The :class:`~softloco.io.modelfile.ModelFile` of ``args.file``: a path, or else the
    name of a shipped model file (``mav-hovering.toml``)."""
    from softloco.io.modelfile import load_model_file
    from softloco.scenarios.files import shipped_files

    path = Path(args.file)
    shipped = shipped_files().get(path.name.removesuffix(".toml"))
    if not path.exists() and path.parent == Path(".") and shipped is not None:
        print(f"softloco: reading the shipped model file {shipped}")
        path = shipped
    return load_model_file(path)


class _FileRun:
    """A model file's run as the outputs see it: ``name``, ``trajectory``, ``metrics``."""

    def __init__(self, spec, trajectory):
        self.name, self.trajectory = spec.name, trajectory
        self.metrics = spec.metrics(trajectory)


def _overview_figure(run, out):
    from softloco.viz.invariants import plot_overview

    return [plot_overview(run.trajectory, out / f"{run.name}_overview.png")]


def _run_file(args):
    """'softloco run FILE.toml': the file's run, its result file, metrics and figure."""
    spec = _model_file(args)
    args.out = args.out or f"out/{spec.name}"
    _check_arguments(args)
    args.no_plots = args.no_plots or not spec.figures
    changes = {} if args.duration is None else {"duration": args.duration}
    trajectory = spec.simulate(output=_result_file(args, spec.name), overwrite=args.overwrite,
                               **changes)
    run = _FileRun(spec, trajectory)
    written = _write_outputs(run, spec.name, args, _overview_figure)
    _report(f"{spec.source}: {spec.model.nb} bodies, {spec.model.nv} coordinates, "
            f"{trajectory.time[-1]:.3f} s simulated in {trajectory.statistics.wall_time:.2f} s",
            run, written)
    return 0 if trajectory.status == "completed" else 1


def _file_summary(spec):
    """(label, text) rows of 'softloco check': bodies and beams, coordinates, mass, loads,
    laws, simulation, and the first six natural frequencies (Hz) about the initial
    configuration at rest, the base clamped, without loads."""
    from softloco.dynamics.statics import natural_frequencies

    model, state = spec.model, spec.initial_state
    beams = [f"{name} (GeometricallyExact)" for name in model.beams] + [
        f"{model.body_names[j]} (FloatingFrame)" for j in model.modal_bodies]
    modal = int((~model.joint_coordinates).sum())
    frequencies, _ = natural_frequencies(model, state.q, state.base_pose, count=6)
    shown = ", ".join(f"{value / (2 * math.pi):.4g}" for value in frequencies)
    return (
        ("bodies", f"{model.nb} (base {model.body_names[0]!r}); beams: "
                   f"{', '.join(beams) or 'none'}"),
        ("coordinates", f"{model.nv} ({model.nv - modal} joint, {modal} modal)"),
        ("total mass", f"{model.total_mass:.6g} kg"),
        ("loads", ", ".join(type(load).__name__ for load in spec.loads) or "none"),
        ("laws", f"{len(spec.motions)} motions, {len(spec.torques)} torques"),
        ("simulation", f"{spec.duration:g} s, {spec.settings.get('method', 'dop853')}, "
                       f"{spec.settings.get('samples', 'default')} samples"),
        ("frequencies", f"{shown} Hz (the first {len(frequencies)}, about the initial "
                        "configuration at rest, base clamped, without loads)"))


def _check_file(args):
    """'softloco check FILE.toml': read the file (any problem is an error) and summarize it."""
    spec = _model_file(args)
    rows = _file_summary(spec)
    print(f"{spec.source}: valid")
    for label, value in rows:
        print(f"  {label:<12} {value}")
    return 0


def _add_file_commands(commands):
    check = commands.add_parser(
        "check", help="validate a model file and summarize it",
        description="Read a model file (docs/model-files.md) and print its bodies, degrees of "
                    "freedom, total mass and first natural frequencies; nothing is written.")
    check.add_argument("file", help="the model file (TOML)")
    check.set_defaults(handler=_check_file)


def _file_run_parser():
    """The parser of 'softloco run FILE.toml'."""
    parser = _Parser(
        prog="softloco run",
        description="Run a model file (docs/model-files.md) and write, into the output folder, "
                    "the result file (HDF5), a metrics JSON and a figure of the base position "
                    "and the energies.")
    parser.add_argument("file", help="the model file (TOML); a shipped one by its name, e.g. "
                                     "mav-hovering.toml")
    parser.add_argument("--duration", type=float, default=None,
                        help="simulated time, s (default: the file's)")
    parser.add_argument("--out", default=None, help="output folder (default out/<name>)")
    parser.add_argument("--no-plots", action="store_true",
                        help="write only the result file and the metrics")
    parser.add_argument("--overwrite", action="store_true",
                        help="replace whatever is at the output paths")
    parser.set_defaults(handler=_run_file)
    return parser


def _common_run_options(parser, scenario, rtol, method, rtol_help=None):
    parser.add_argument("--duration", type=float, default=None,
                        help="simulated time, s (default: see --cycles / --periods)")
    parser.add_argument("--method", default=method,
                        choices=("dopri5", "dop853", "radau", "rk4", "verlet"),
                        help=f"integrator (default {method})")
    parser.add_argument("--rtol", type=float, default=rtol,
                        help=f"relative tolerance (default {rtol_help or format(rtol, 'g')})")
    parser.add_argument("--atol", type=float, default=1e-8, help="absolute tolerance (default 1e-8)")
    parser.add_argument("--out", default=f"out/{scenario}",
                        help=f"output folder (default out/{scenario})")
    parser.add_argument("--no-plots", action="store_true",
                        help="write only the result file and the metrics (no figures, no animation)")
    parser.add_argument("--no-animation", action="store_true", help="write the figures but no animation")
    parser.add_argument("--overwrite", action="store_true",
                        help="replace whatever is at the output paths (a file that is not a "
                             "softloco result, a link, a FIFO)")


def _add_run_commands(commands):
    run = commands.add_parser(
        "run", help="run one of the paper's scenarios (figures, animation, metrics) or a model "
                    "file ('softloco run FILE.toml --help')",
        description="Run one of the paper's two applications and write, into the output folder, "
                    "the result file (HDF5), the figures mirroring the paper's, an animation "
                    "(MP4 with ffmpeg, else GIF) and a metrics JSON; or run a model file: "
                    "'softloco run FILE.toml' (see 'softloco run FILE.toml --help').",
    )
    scenarios = run.add_subparsers(dest="scenario", required=True, metavar="SCENARIO")
    mav = scenarios.add_parser(
        "mav-hovering", help="hovering flight of a moth-like MAV with passively twisting wings",
        description="Section 7 of the paper: a rigid body with two wings whose stroke is imposed "
                    "(A = 50 deg, 25 Hz) and whose leading edges twist passively under "
                    "quasi-steady aerodynamics (Figs 4-6). By default a hover controller flies "
                    "it through the stroke (amplitude for altitude, mean offset for pitch, "
                    "left-right amplitude difference for roll) and the summary says whether "
                    "the hover holds; --open-loop runs the paper's open-loop flight.",
    )
    mav.add_argument("--open-loop", action="store_true",
                     help="no controller: the paper's run (calibrated parameters, 10 cycles)")
    mav.add_argument("--parameters", default=None, choices=("calibrated", "paper", "controlled"),
                     help="parameter set: the paper's as printed, the calibrated set that "
                          "reproduces its twist and lift (default with --open-loop), or the "
                          "controlled variant, lighter wings on a heavier body (default; "
                          "docs/reproduction.md)")
    mav.add_argument("--cycles", type=float, default=None,
                     help="stroke cycles to simulate (default 25, or 10 with --open-loop)")
    mav.add_argument("--climb", type=float, default=0.0,
                     help="commanded climb, m, at constant rate over 0.4 s (default 0: hover)")
    mav.add_argument("--pitch", type=float, default=0.0,
                     help="pitch set point, deg about s0 (default 0: upright)")
    for axis, default in (("altitude", "8 1 80"), ("pitch", "0.3 0.04 0"), ("roll", "0.3 0.04 0")):
        mav.add_argument(f"--{axis}-gains", nargs=3, default=None, metavar=("KP", "KD", "KI"),
                         help=f"the {axis} channel's PID gains (default {default})")
    mav.add_argument("--wing-model", default="ffa", choices=("ffa", "gea"),
                     help="floating-frame wings (one torsion mode, the paper's) or geometrically exact")
    mav.add_argument("--segments", type=int, default=10, help="segments per wing with --wing-model gea")
    mav.add_argument("--coefficients", default="paper", choices=("paper", "dickinson"),
                     help="lift and drag coefficients: eq. 42 or the full Dickinson 1999 fit")
    mav.add_argument("--rotational", action="store_true", help="add the rotational-circulation force")
    mav.add_argument("--added-mass", action="store_true",
                     help="add the wings' added mass (geometrically exact wings only)")
    mav.add_argument("--tethered", action="store_true",
                     help="hold the body still (measure the lift of the flapping wings)")
    _common_run_options(mav, "mav-hovering", None, "dopri5",
                        rtol_help="1e-5 under the hover controller, 1e-6 with --open-loop")
    mav.set_defaults(handler=_run_mav)
    fish = scenarios.add_parser(
        "dead-fish-kvs", help="a dead fish swimming upstream in a Karman vortex street",
        description="Section 8 of the paper: a passive planar Kirchhoff beam (50 segments, 6 Gauss "
                    "points) in the flow of a Karman vortex street (64 vortices) under "
                    "large-amplitude elongated-body hydrodynamics (Fig. 7).",
    )
    fish.add_argument("--periods", type=float, default=5,
                      help="vortex-passage periods to simulate (0.437 s each, default 5)")
    fish.add_argument("--segments", type=int, default=50, help="beam segments (default 50)")
    fish.add_argument("--gauss-points", type=int, default=6, help="Gauss points per segment (default 6)")
    fish.add_argument("--no-vortices", action="store_true",
                      help="control run in the uniform stream, without the street")
    fish.add_argument("--core-radius", type=float, default=0.015,
                      help="regularized vortex core radius, m (default 0.015)")
    fish.add_argument("--phase", type=float, default=0.0, help="street phase x0, m (default 0)")
    fish.add_argument("--flow-couple", default="derived", choices=("derived", "none"),
                      help="the couple of eq. 48 (see docs/reproduction.md)")
    fish.add_argument("--no-wake", action="store_true", help="drop the tip (wake) wrench of eq. 44")
    fish.add_argument("--drag", action="store_true",
                      help="add skin friction and form drag (not in the paper)")
    _common_run_options(fish, "dead-fish-kvs", 1e-5, "radau")
    fish.set_defaults(handler=_run_fish)
    _add_eel_command(scenarios)
    _add_snake_command(scenarios)


#: numeric option -> (lowest, highest): the accepted range (lowest excluded for real options,
#: included for integer ones; highest included)
RANGES = {"duration": (0.0, 1e4), "dt": (0.0, 1.0), "rtol": (0.0, 0.5), "atol": (0.0, 1.0),
          "cycles": (0.0, 1e4), "periods": (0.0, 1e4), "segments": (1, 1000),
          "gauss_points": (1, 64), "core_radius": (0.0, 1.0), "phase": (-1e3, 1e3)}


def _check_arguments(args):
    """Refuse NaN, inf and values outside :data:`RANGES`, and an ``--out`` that is not a
    folder, naming the option (before anything runs)."""
    from softloco.errors import SoftlocoError, field_error
    from softloco.validation import as_number

    out = getattr(args, "out", None)
    if out is not None and os.path.lexists(out) and not Path(out).is_dir():
        raise field_error(SoftlocoError, "--out", args.out, "names a file, not a folder")
    for dest, (lowest, highest) in RANGES.items():
        value = getattr(args, dest, None)
        if value is None:
            continue
        option = "--" + dest.replace("_", "-")
        number = as_number(value, option, SoftlocoError, minimum=lowest,
                           inclusive=isinstance(lowest, int))
        if number > highest:
            raise field_error(SoftlocoError, option, value, f"must be at most {highest:g}")


class _Parser(argparse.ArgumentParser):
    """argparse, its errors on one line as softloco's own (exit code 2)."""

    def error(self, message):
        self.exit(2, f"softloco: error: {message} (see '{self.prog} --help')\n")


def announce_first_compilation():
    """Say on stderr, in one line, when this command compiles kernels (their on-disk Numba
    cache does not exist yet: the first run after installing or upgrading), with the progress
    on a terminal (:mod:`softloco._compile_notice`); returns the listener, to be uninstalled
    when the command ends."""
    from softloco import _compile_notice

    return _compile_notice.replace_default()


def main(argv=None):
    """Entry point of the ``softloco`` command."""
    from softloco import __version__
    parser = _Parser(
        prog="softloco",
        description="Locomotion dynamics of bio-inspired robots with soft appendages "
                    "(Boyer, Porez, Morsli, Morel 2016). 'softloco run SCENARIO --help' lists a "
                    "scenario's options.",
    )
    parser.add_argument("--version", action="version", version=f"softloco {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    demo = commands.add_parser(
        "demo", help="release a free-floating branching chain in space and report momentum drift",
        description="Release a free-floating branching chain in space (no gravity) with random "
                    "joint velocities, integrate it with RK4 and report how well the spatial "
                    "momentum and the energy are conserved.",
    )
    demo.add_argument("--duration", type=float, default=2.0, help="simulated time, s (default 2)")
    demo.add_argument("--dt", type=float, default=1e-3, help="time step, s (default 1e-3)")
    demo.add_argument("--out", default="out/demo", help="output folder (default out/demo)")
    demo.add_argument("--no-plots", action="store_true", help="do not write figures")
    demo.set_defaults(handler=_demo)
    _add_run_commands(commands)
    _add_file_commands(commands)
    from softloco.viz.cli_commands import add_viewer_commands

    add_viewer_commands(commands)
    from softloco.study.cli import add_study_command

    add_study_command(commands)
    argv = sys.argv[1:] if argv is None else list(argv)
    runs_file = argv[:1] == ["run"] and len(argv) > 1 and argv[1].endswith(".toml")
    args = _file_run_parser().parse_args(argv[1:]) if runs_file else parser.parse_args(argv)
    from softloco import _compile_notice
    from softloco.errors import SoftlocoError

    try:
        _check_arguments(args)
        notice = announce_first_compilation()
        try:
            return args.handler(args)
        finally:
            _compile_notice.uninstall(notice)
    except SoftlocoError as error:
        # bad input or a diverged run: say what, without a traceback; a diverged run's samples
        # are in its result file
        print(f"softloco: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
