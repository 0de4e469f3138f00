"""Write the terrain of a scene as GeoTIFF, its release field and a hillshade/contour figure.

Works on any scene (the model does not matter): the scene's [terrain] and [release] are used.
"""

from __future__ import annotations

NAME = "terrain"
HELP = "write a scene's terrain (GeoTIFF), release field and figure"
ORDER = 20

DEFAULT_SCENE = "valley_terrain"


def configure(parser) -> None:
    parser.add_argument("scene", nargs="?", default=None,
                        help=f"scene file or embedded scene name (default: {DEFAULT_SCENE})")
    parser.add_argument("--out", default=None, help="output directory (default: the scene's output.directory)")


def run(args) -> int:
    # lazy: a command imports what it needs when it runs (start-up speed; thread settings before numpy)
    from runout.errors import InputError
    from runout.io.outdir import check_writable
    from runout.models import model_output_dir
    from runout.resources import check_terrain
    from runout.run import print_summary, write_json
    from runout.scene.load import load_scene
    from runout.scene.terrain import build_terrain
    from runout.terrain_model import write_terrain_products

    scene = load_scene(args.scene, default=DEFAULT_SCENE)
    if "terrain" not in scene.values or scene.values["terrain"] is None:
        raise InputError(f"{scene.source}: this scene has no [terrain] section")
    check_terrain(scene.terrain, scene.source)
    out = check_writable(model_output_dir(args.out, scene.output.directory))
    terrain = build_terrain(scene.terrain)
    summary = write_terrain_products(terrain, scene.values.get("release"), out, scene.output.figures)
    summary["scene_source"] = scene.source
    summary["scene"] = scene.to_dict()
    write_json(out / "terrain_summary.json", summary)
    print_summary(summary, out)
    return 0
