"""Run a scene (a TOML file or an embedded scene name) and write its products.

Without SCENE the embedded default scene runs: the paper's parabolic valley with the point-mass model
and lateral spreading. Products go to ./runout-output/ unless --out or the scene's [output] says
otherwise.
"""

from __future__ import annotations

NAME = "simulate"
HELP = "run a scene and write its products (the main job)"
ORDER = 10

DEFAULT_SCENE = "valley"


def configure(parser) -> None:
    parser.add_argument("scene", nargs="?", default=None,
                        help=f"scene file or embedded scene name (default: {DEFAULT_SCENE})")
    parser.add_argument("--out", default=None, help="output directory (default: the scene's output.directory)")
    parser.add_argument("--resume", default=None, metavar="DIR",
                        help="continue an interrupted run from the checkpoints in DIR (writes into DIR)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a scene value, e.g. --set effects.friction.mu=0.25 (TOML value)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args) -> int:
    # lazy: a command imports what it needs when it runs (start-up speed; thread settings before numpy)
    from runout.run import run_scene
    from runout.scene.load import load_scene
    from runout.scene.overrides import parse_overrides

    scene = load_scene(args.scene, default=DEFAULT_SCENE)
    if args.set:
        scene = scene.with_values(parse_overrides(args.set))
    out = args.resume if args.resume is not None else args.out
    summary, out_dir = run_scene(scene, out_dir=out, resume=args.resume is not None,
                                 progress=not args.no_progress)
    # lazy: a command imports what it needs when it runs (start-up speed; thread settings before numpy)
    from runout.run import print_summary

    print_summary(summary, out_dir)
    return 0
