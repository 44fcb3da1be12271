"""``softloco study STUDY.toml``: the command line of parameter studies (docs/studies.md)."""

import sys
from importlib import resources
from pathlib import Path


def add_study_command(commands):
    """Add the ``study`` subcommand to the subparsers ``commands``."""
    study = commands.add_parser(
        "study", help="run a parameter study (sweep, sampling, calibration) on a dask cluster",
        description="Run the cases of a study file (docs/studies.md) on a local dask cluster "
                    "(one single-threaded worker per core) or on an existing one; each case's "
                    "result file and metrics are written as it finishes, into OUT/cases and "
                    "OUT/summary.csv; running the study again skips the finished cases.")
    study.add_argument("file", help="the study file (TOML); a shipped one by its name: "
                                    "mav-calibration.toml, mav-g-scan.toml, "
                                    "dead-fish-sensitivity.toml")
    study.add_argument("--out", default=None, help="output folder (default out/<study name>)")
    study.add_argument("--scheduler", default=None,
                       help="address of an existing dask scheduler, e.g. tcp://host:8786")
    study.add_argument("--workers", type=int, default=None,
                       help="worker processes of the local cluster (default: one per core)")
    study.add_argument("--cache-dir", default=None,
                       help="NUMBA_CACHE_DIR of the local cluster's workers (e.g. node-local "
                            "scratch)")
    study.add_argument("--rerun-failed", action="store_true", help="run the failed cases again")
    study.add_argument("--no-progress", action="store_true", help="no progress bar")
    study.add_argument("--no-plots", action="store_true", help="no summary figures")
    study.add_argument("--update-doc", nargs="?", const="", default=None, metavar="DOCUMENT",
                       help="write the study's [table] into the marked region of DOCUMENT "
                            "(default: the [table] document)")
    study.set_defaults(handler=run_command)


def shipped_studies():
    """{name: path} of the study files shipped with softloco (next to this module, in
    ``files/``): the MAV calibration, the MAV's G scan, the dead fish's sensitivity."""
    folder = resources.files("softloco.study") / "files"
    return {entry.name.removesuffix(".toml"): entry for entry in folder.iterdir()
            if entry.name.endswith(".toml")}


def study_file(name):
    """The path ``name``, or else the shipped study file of that name (``mav-g-scan.toml``)."""
    path = Path(name)
    shipped = shipped_studies().get(path.name.removesuffix(".toml"))
    if not path.exists() and path.parent == Path(".") and shipped is not None:
        print(f"softloco: reading the shipped study file {shipped}")
        return Path(str(shipped))
    return path


def run_command(args):
    """Run the study of ``args``; exit code 0 if every case is done, 1 if some failed, 130 if
    interrupted."""
    from softloco.errors import field_error
    from softloco.study.engine import StudyInterrupted
    from softloco.study.runner import run_study
    from softloco.study.spec import StudyError
    from softloco.study.tables import update_document

    if args.workers is not None and args.workers < 1:
        raise field_error(StudyError, "--workers", args.workers, "must be >= 1")
    try:
        result = run_study(study_file(args.file), out=args.out, scheduler=args.scheduler,
                           workers=args.workers, rerun_failed=args.rerun_failed,
                           progress=not args.no_progress, cache_dir=args.cache_dir,
                           figures=not args.no_plots)
    except StudyInterrupted as stop:
        print(f"softloco: {stop}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:            # before the cases: while starting or warming up
        print("softloco: interrupted before any case ran", file=sys.stderr)
        return 130
    print(f"{result.study.name}: {result.count('done')} done, {result.count('failed')} failed "
          f"({result.run} run now); summary {result.summary}")
    if result.optimum is not None:
        print(f"  best: {result.optimum.best_case} {result.optimum.best_values} "
              f"(objective {result.optimum.fun:.4g})")
    for path in result.figures:
        print(f"  {path}")
    if args.update_doc is not None:
        written = update_document(result.study, result.summary, args.update_doc or None)
        print(f"  table written into {written}")
    return 0 if result.count("failed") == 0 else 1
