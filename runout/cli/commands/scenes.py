"""List the embedded scenes, or print one as TOML to copy and edit."""

from __future__ import annotations

NAME = "scenes"
HELP = ("list embedded scenes; 'runout scenes show NAME' prints one; "
        "'runout scenes keys [MODEL]' prints the scene-key reference")
ORDER = 40


def configure(parser) -> None:
    parser.add_argument("action", nargs="?", choices=("list", "show", "keys"), default="list")
    parser.add_argument("name", nargs="?", help="scene to show (show), model to describe (keys)")
    parser.add_argument("--write", metavar="PATH", help="keys: write the reference of every model to PATH")


def run(args) -> int:
    # lazy: a command imports what it needs when it runs (start-up speed; thread settings before numpy)
    from runout.errors import InputError
    from runout.scene.catalog import embedded_scene, embedded_scenes

    if args.action == "keys":
        return _keys(args)
    if args.action == "show":
        if not args.name:
            raise InputError("'runout scenes show' needs a scene name (see 'runout scenes')")
        print(embedded_scene(args.name).text, end="")
        return 0
    scenes = embedded_scenes()
    width = max((len(n) for n in scenes), default=4)
    for name, scene in scenes.items():
        print(f"{name:<{width}}  {scene.model:<10}  {scene.description}")
    return 0


def _keys(args) -> int:
    # lazy: a command imports what it needs when it runs (start-up speed; thread settings before numpy)
    from runout.scene import keys_doc

    if args.write:
        print(f"wrote {keys_doc.write(args.write)}")
    else:
        print(keys_doc.render(None if args.name is None else (args.name,)), end="")
    return 0
