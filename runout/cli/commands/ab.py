"""The α–β model (Lied & Bakkehøi 1980; AvaFrame com2AB) on the profiles of an avalanche path.

TARGET is an AvaFrame avalanche directory (Inputs/ DEM, Inputs/LINES/*AB*.shp, Inputs/POINTS/*.shp) or
a hazard scene file (its terrain and thalweg, or --path). Prints β, α and the runout points at α,
α ± 1 SD, α − 2 SD per profile; writes ab_results.json, ab_points.csv and ab_profile_<name>.png
(docs/hazard.md, "The α–β model"). With an AvaFrame reference (reference/*/aimec/aimec_summary.json)
and path_aimec, it also prints the α point on the thalweg next to the reference's runout.
"""

from __future__ import annotations

NAME = "ab"
HELP = "alpha-beta runout estimate on avalanche path profiles (AvaFrame com2AB's model)"
ORDER = 18


def configure(parser) -> None:
    parser.add_argument("target", help="AvaFrame avalanche directory or hazard scene file")
    parser.add_argument("--parameters", default="austria", metavar="SET",
                        help="regression set: austria (AvaFrame's default), austria_small, norway "
                             "(Lied & Bakkehoi 1980)")
    parser.add_argument("--path", default=None, metavar="FILE", help="profile line(s) (.shp or GeoJSON)")
    parser.add_argument("--split", default=None, metavar="FILE", help="split point shapefile")
    parser.add_argument("--step-m", type=float, default=10.0, help="profile resampling step (m, default 10)")
    parser.add_argument("--out", default="runout-ab", help="output directory (default runout-ab)")


def _reference_runout(root, terrain, results):
    """Reference sRunout on path_aimec and the α point projected onto it (AvaFrame directories)."""
    from pathlib import Path

    from runout.analysis.reference import read_reference
    from runout.analysis.thalweg import Thalweg

    line = Path(root) / "Inputs" / "LINES" / "path_aimec.shp"
    refs = sorted(p for p in (Path(root) / "reference").glob("*") if p.is_dir()) if (Path(root) / "reference").is_dir() else []
    if not line.is_file() or not refs:
        return None
    nulls = [p for p in refs if p.name.endswith("NullTest")] or refs
    ref = read_reference(nulls[0])
    if "sRunout" not in ref.aimec:
        return None
    th = Thalweg.from_file(line)
    out = {"reference": ref.name, "sRunout_m": float(ref.aimec["sRunout"]), "profiles": {}}
    for prof, res in results:
        s, _, inside = th.project([res.points["alpha"]["x_m"]], [res.points["alpha"]["y_m"]])
        out["profiles"][res.name] = float(s[0]) if inside[0] else float("nan")
    return out


def run(args) -> int:
    import json
    from pathlib import Path

    from runout.analysis.alphabeta import (
        alpha_beta_on_terrain,
        parameter_set,
        read_lines,
        read_points,
    )
    from runout.analysis.alphabeta_case import ab_for_avaframe
    from runout.analysis.alphabeta_figure import plot_profile
    from runout.errors import InputError
    from runout.io.atomic import write_text
    from runout.io.table import write_csv

    if not args.step_m > 0:
        raise InputError(f"--step-m {args.step_m}: expected a positive number")
    target = Path(args.target)
    params = parameter_set(args.parameters)
    ref = None
    if target.is_dir() and args.path is None:
        terrain, results = ab_for_avaframe(target, set_name=args.parameters, step_m=args.step_m)
        ref = _reference_runout(target, terrain, results)
    else:
        from runout.scene.load import load_scene
        from runout.scene.terrain import build_terrain

        if target.is_dir():
            import dem_terrains
            from runout.analysis.alphabeta_case import avaframe_ab_inputs

            terrain = dem_terrains.read_dem(avaframe_ab_inputs(target)[0])
        else:
            scene = load_scene(str(target))
            terrain = build_terrain(scene.terrain)
        if args.path is not None:
            lines = read_lines(args.path)
        else:
            hz = scene.values.get("hazard") if not target.is_dir() else None
            if hz is None or (hz.thalweg is None and hz.thalweg_points_m is None):
                raise InputError(f"{target}: no profile: give --path FILE or a scene with [hazard] thalweg")
            import numpy as np

            from runout.analysis.thalweg import Thalweg

            th = Thalweg.from_file(hz.thalweg) if hz.thalweg is not None else Thalweg.from_points(hz.thalweg_points_m)
            lines = [("thalweg", np.asarray(th.xy))]
        split = read_points(args.split) if args.split else None
        results = alpha_beta_on_terrain(terrain, lines, params, split_points=split, step_m=args.step_m)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    print(f"alpha-beta, parameter set {params.name}: {params.source}")
    print(f"  alpha = {params.k1:g} beta + {params.k2:g} z'' + {params.k3:g} H0 + {params.k4:g}, SD {params.sd_deg:g} deg")
    for prof, res in results:
        ref_s = None
        line = f"{res.name:>10}: beta {res.beta_deg:6.2f} deg at s {res.s_beta_m:7.1f} m, z'' {res.z2_per_m:.3e} /m, " \
               f"H0 {res.h0_m:6.1f} m, alpha {res.alpha_deg:6.2f} deg"
        print(line)
        for key, pt in res.points.items():
            rows.append([res.name, key, pt["angle_deg"], pt["s_m"], pt["x_m"], pt["y_m"], pt["z_m"]])
            print(f"{'':>12}{key:>10} {pt['angle_deg']:6.2f} deg: s {pt['s_m']:7.1f} m  (x {pt['x_m']:.1f}, y {pt['y_m']:.1f})")
        if ref is not None and res.name in ref["profiles"]:
            s_alpha = ref["profiles"][res.name]
            print(f"{'':>12}on path_aimec: alpha point at s {s_alpha:.1f} m, reference {ref['reference']} "
                  f"sRunout {ref['sRunout_m']:.1f} m ({s_alpha - ref['sRunout_m']:+.1f} m)")
        plot_profile(prof, res, out / f"ab_profile_{res.name}.png", reference_s_m=ref_s)
    write_csv(out / "ab_points.csv", ["profile", "point", "angle_deg", "s_m", "x_m", "y_m", "z_m"], rows)
    data = {"parameter_set": {"name": params.name, "k1": params.k1, "k2": params.k2, "k3": params.k3,
                              "k4": params.k4, "sd_deg": params.sd_deg, "source": params.source},
            "profiles": [res.to_dict() for _, res in results], "reference": ref}
    write_text(out / "ab_results.json", json.dumps(data, indent=2, allow_nan=True))
    print(f"{'products':>10}: {out}/")
    return 0
