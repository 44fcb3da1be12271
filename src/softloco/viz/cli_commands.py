"""The ``softloco view`` and ``softloco animate`` commands (their parsers and handlers)."""

from pathlib import Path


def _positive(option, kind=float, most=None):
    """An argparse type: a finite number > 0 (at most ``most``), naming ``option`` otherwise."""
    import argparse
    import math

    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{option} {text!r}: not a number") from None
        if not math.isfinite(value) or value <= 0 or (most is not None and value > most):
            bound = "" if most is None else f" and at most {most}"
            raise argparse.ArgumentTypeError(f"{option} {text!r}: must be > 0{bound}")
        return value

    return parse


def _view(args):
    from softloco.viz.viewer import export, view

    if args.export:
        written = export(args.results, args.export, speed=args.speed)
        print(f"softloco: recording written to {written} (opens offline in a browser)")
        return 0
    view(args.results, port=args.port, host=args.host, speed=args.speed)
    return 0


def _animate(args):
    from softloco.viz.movie import animate_result

    out = Path(args.movie) if args.movie else Path(args.result).with_name(
        Path(args.result).stem + "_animation.mp4")
    written = animate_result(args.result, out, frames=args.frames, fps=args.fps)
    print(f"softloco: animation written to {written}")
    return 0


def add_viewer_commands(commands):
    """Add 'view' and 'animate' to the subcommands ``commands`` of the softloco parser."""
    view = commands.add_parser(
        "view", help="show result files in 3-D in the browser (or --export an offline page)",
        description="Serve an interactive 3-D view of one or several result files, side by "
                    "side (docs/viewer.md): bodies, beams as tubes, wings as surfaces, the "
                    "flow's vortices or arrows; a timeline with play, pause, speed and a "
                    "camera following the base. --export writes a self-contained page instead.")
    view.add_argument("results", nargs="+", help="result files (HDF5) of softloco runs")
    view.add_argument("--port", type=_positive("--port", int, 65535), default=8080,
                      help="port to serve on (default 8080; the next free one if taken)")
    view.add_argument("--host", default="127.0.0.1",
                      help="address to listen on (default 127.0.0.1: this machine only)")
    view.add_argument("--speed", type=_positive("--speed"), default=None,
                      help="playback speed, simulated s per s (default: the run in 10 s)")
    view.add_argument("--export", default=None, metavar="PATH",
                      help="write the recording to PATH (.html, or a folder for index.html) "
                           "instead of serving")
    view.set_defaults(handler=_view)
    animate = commands.add_parser(
        "animate", help="write an MP4 (or GIF) animation of a result file",
        description="Animate any result file in 3-D (the view following the base): MP4 "
                    "through imageio-ffmpeg's ffmpeg, an animated GIF if it is missing.")
    animate.add_argument("result", help="the result file (HDF5)")
    # a file, not the output folder that '--out' (dest 'out') names in the other commands
    animate.add_argument("--out", dest="movie", default=None,
                         help="output file (default <result>_animation.mp4 next to it)")
    animate.add_argument("--frames", type=_positive("--frames", int, 100000), default=100,
                         help="frames, evenly spaced over the run (default 100)")
    animate.add_argument("--fps", type=_positive("--fps", int, 240), default=20,
                         help="frames per second (default 20)")
    animate.set_defaults(handler=_animate)
