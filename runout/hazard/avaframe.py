"""A hazard scene built from an AvaFrame avalanche directory as it is.

Layout (AvaFrame's ``data/<case>/``)::

    Inputs/<dem>.asc | <dem>.tif        the DEM (exactly one)
    Inputs/REL/*.shp                    release polygons (attribute thickness, optional ci95)
    Inputs/LINES/path_aimec.shp         the thalweg of ana3AIMEC (optional)
    reference/<test>/*_ppr.*            a reference result (optional; aimec/aimec_summary.json)

The release is ``release`` if given, else the reference's ``releaseScenario`` (its com1DFA
configuration), else the only release file. The reference is ``reference`` if given, else the first
``*NullTest`` (no entrainment, no resistance: what the point-mass model without those effects
represents); a directory without one (avaParabola: a forest-resistance run; avaHelixChannel: an
entrainment run) is compared with its reference only when ``reference`` names it, and the report then
carries a warning in its first line.

Defaults of the physics (docs/hazard.md): Coulomb friction (mu calibrated to the α–β runout point of
``Inputs/LINES/pathAB.shp``, as AvaFrame's com3Hybrid, or taken from the release volume class; never
fitted to the reference unless asked) and Voellmy drag with xi = 1500 m/s^2 and the flow height equal to the release
thickness; ``lift_off = "continue"`` for the noisy curvature of a 5 m DEM; an ensemble varying mu
(normal, std 0.02), xi (lognormal, sigma 0.3) and the release thickness (ci95 of the release file where
present, else normal with std 0.15 of the thickness).
"""

from __future__ import annotations

from pathlib import Path

from runout.errors import InputError


def _choose(paths: list[Path], name: str | None, what: str, where: Path, option: str | None = None) -> Path:
    if name is not None:
        for p in paths:
            if p.stem == name or p.name == name:
                return p
        raise InputError(f"{where}: no {what} {name!r} (found: {', '.join(p.stem for p in paths) or 'none'})")
    if len(paths) == 1:
        return paths[0]
    how = f"choose one with {option} NAME" if option else "keep one"
    raise InputError(f"{where}: {len(paths)} {what}s ({', '.join(p.name for p in paths)}); {how}")


def _avaframe_inputs(directory) -> tuple[Path, Path, Path]:
    """The avalanche directory, its ``Inputs/`` folder and its one DEM (one-line errors otherwise)."""
    root = Path(directory).expanduser().resolve()
    inputs = root / "Inputs"
    if not inputs.is_dir():
        raise InputError(f"{root}: not an AvaFrame avalanche directory (no Inputs/ folder)")
    dems = sorted(p for p in inputs.iterdir() if p.suffix.lower() in (".asc", ".tif", ".tiff") and p.is_file())
    if not dems:
        raise InputError(f"{inputs}: no DEM (.asc or .tif) in it")
    dem = _choose(dems, None, "DEM", inputs)
    return root, inputs, dem


def release_attributes(path: Path) -> tuple[float | None, float | None]:
    """Thickness and ci95 of the first polygon of a release file (None where absent)."""
    from dem_terrains.vector import read_polygons

    features, _ = read_polygons(path)
    if not features:
        return None, None
    props = {k.lower(): v for k, v in features[0].properties.items()}

    def number(key):
        try:
            value = float(props.get(key))
        except (TypeError, ValueError):
            return None
        return value if value > 0 else None

    return number("thickness"), number("ci95")



def _reference_dirs(ref_root: Path) -> list[Path]:
    """The result folders under ``reference/`` that hold a peak-pressure file (sorted)."""
    if not ref_root.is_dir():
        return []
    return sorted(p for p in ref_root.iterdir() if p.is_dir() and any(p.glob("*_ppr.*")))


def _release_of(inputs: Path, release: str | None, ref) -> tuple[Path, float, float | None]:
    """``(release shapefile, thickness m, ci95 m)`` of ``Inputs/REL``: the one named by ``release``, else
    the reference's release scenario where there are several, else the only one; thickness 1 m where the
    file gives none."""
    rels = sorted((inputs / "REL").glob("*.shp")) if (inputs / "REL").is_dir() else []
    if not rels:
        raise InputError(f"{inputs / 'REL'}: no release shapefile (*.shp)")
    wanted = release if release is not None else (ref.release_scenario if ref is not None and
                                                  ref.release_scenario and len(rels) > 1 else None)
    rel = _choose(rels, wanted, "release file", inputs / "REL", "--release")
    thickness, ci95 = release_attributes(rel)
    return rel, thickness or 1.0, ci95

def avaframe_scene(directory: str | Path, *, release: str | None = None, reference: str | None = None,
                   members: int = 200, calibrate: bool | str = True, target_angle_deg: float | None = None,
                   out_dir: str | None = None) -> dict:
    """The scene data (a dict for :func:`runout.scene.load.validate`) of an AvaFrame directory.

    ``calibrate``: False (the scene's mu 0.3), True (the default target: the α–β runout point of
    ``Inputs/LINES/*AB*.shp`` with the split point where the directory has them, else the release
    volume class), or a target name (``alphabeta``, ``volume_class``, ``reference``,
    ``runout_angle`` with ``target_angle_deg``). Never the reference unless asked.
    """
    from runout.analysis.reference import read_reference

    root, inputs, dem = _avaframe_inputs(directory)
    ref_root = root / "reference"
    refs = _reference_dirs(ref_root)
    ref_dir = None
    if reference is not None:
        ref_dir = _choose(refs, reference, "reference", ref_root, "--reference")
    ref = read_reference(ref_dir) if ref_dir is not None else None
    if reference is None:
        # only a null simulation is compared without being named (the point mass has no entrainment or
        # forest): never a res/ent run silently
        nulls = [r for r in (read_reference(p) for p in refs) if r.is_null_test]
        ref = nulls[0] if nulls else None
    rel, thickness, ci95 = _release_of(inputs, release, ref)
    thalweg = inputs / "LINES" / "path_aimec.shp"
    data: dict = {
        "model": "hazard",
        "description": f"{root.name}: point-mass hazard study built from the AvaFrame directory",
        "terrain": {"kind": "dem", "path": str(dem)},
        "release": {"kind": "polygons", "path": str(rel), "density_kg_per_m3": 200.0},
        "effects": {"friction": {"mu": 0.3},
                    "turbulent_drag": {"xi_m_per_s2": 1500.0, "flow_height_m": float(thickness)}},
        "numerics": {"dt_s": 0.05, "t_max_s": 400.0, "lift_off": "continue"},
        "hazard": {},
        "ensemble": {"members": int(members), "vary": {
            "effects.friction.mu": {"distribution": "normal", "std": 0.02, "min": 0.02},
            "effects.turbulent_drag.xi_m_per_s2": {"distribution": "lognormal", "sigma": 0.3},
            "release.thickness_m": ({"distribution": "ci95", "min": 0.2 * thickness} if ci95 else
                                    {"distribution": "normal", "std": 0.15 * thickness, "min": 0.2 * thickness}),
        }},
        "output": {"directory": out_dir or f"runout-hazard-{root.name}", "flow_density_kg_per_m3": 200.0},
    }
    if thalweg.is_file():
        data["hazard"]["thalweg"] = str(thalweg)
    if ref is not None:
        data["reference"] = {"directory": str(ref.directory), "resampling": "nearest"}
    if calibrate is not False:
        data["calibration"] = calibration_table(inputs, calibrate, target_angle_deg, thalweg.is_file())
    return data


def calibration_table(inputs: Path, calibrate, target_angle_deg, has_thalweg: bool) -> dict:
    """The ``[calibration]`` of an AvaFrame directory's scene (see :func:`avaframe_scene`)."""
    ab = sorted((inputs / "LINES").glob("*AB*.shp")) if (inputs / "LINES").is_dir() else []
    split = sorted((inputs / "POINTS").glob("*.shp")) if (inputs / "POINTS").is_dir() else []
    kind = calibrate
    if calibrate is True:
        kind = "runout_angle" if target_angle_deg is not None else \
            ("alphabeta" if ab and has_thalweg else "volume_class")
    table = {"parameters": ["mu"], "target": kind, "mu_range": [0.01, 1.0]}
    if kind == "alphabeta":
        if not ab:
            raise InputError(f"{inputs / 'LINES'}: no *AB*.shp profile for the alpha-beta target")
        table["ab_path"] = str(ab[0])
        if split:
            table["ab_split_point"] = str(split[0])
    if kind == "runout_angle":
        if target_angle_deg is None:
            raise InputError("--target-angle DEG: missing for the runout_angle target")
        table["target_runout_angle_deg"] = float(target_angle_deg)
    return table


def _reference_of(root: Path, reference: str | None):
    """The reference a flow scene of ``root`` is compared with: the named one, else the first null test,
    else the first reference of any simulation type (the flow models entrainment and resistance)."""
    from runout.analysis.reference import read_reference

    ref_root = root / "reference"
    refs = _reference_dirs(ref_root)
    if reference is not None:
        return read_reference(_choose(refs, reference, "reference", ref_root, "--reference"))
    loaded = [read_reference(p) for p in refs]
    nulls = [r for r in loaded if r.is_null_test]
    return nulls[0] if nulls else (loaded[0] if loaded else None)


def flow_avaframe_scene(directory: str | Path, *, release: str | None = None, reference: str | None = None,
                        members: int = 24, workers: int = 1, out_dir: str | None = None) -> dict:
    """A hazard scene of flow members (``[hazard] model = "flow"``) built from an AvaFrame directory.

    The flow runs AvaFrame's ``samosat`` law with the parameter set of the release volume class
    (``auto``: samosATAuto), the centrifugal term in its normal stress (``curvature``, com1DFA's default
    curvAccInFriction = 1) and the reference's simulation type: ``ent`` adds ``[effects.entrainment]``
    with ``Inputs/ENT/*.shp`` (its ``thickness`` attribute), ``res`` adds ``[effects.resistance]`` with
    ``Inputs/RES/*.shp``, ``entres`` both; ``null`` (or no reference) neither. Nothing is fitted to the
    reference. The ensemble varies the samosAT mu (normal, std 0.02 around the set's value) and the
    release thickness (the release file's ci95, else normal with a 15 % standard deviation).
    """
    root, inputs, dem = _avaframe_inputs(directory)
    ref = _reference_of(root, reference)
    rel, thickness, ci95 = _release_of(inputs, release, ref)
    sim_type = (ref.sim_type if ref is not None else None) or "null"
    # com1DFA's default curvAccInFriction = 1: the centrifugal acceleration enters the normal stress of the
    # friction law (our ``curvature`` effect); its curvAccInTangent = 0 (not in the tangential equation)
    effects: dict = {"samosat": {"parameter_set": "auto"}, "curvature": {}}
    for kind, folder, effect in (("ent", "ENT", "entrainment"), ("res", "RES", "resistance")):
        if kind in sim_type:
            files = sorted((inputs / folder).glob("*.shp")) if (inputs / folder).is_dir() else []
            if not files:
                raise InputError(f"{inputs / folder}: the reference is a {sim_type} run but there is no *.shp")
            effects[effect] = {"path": str(files[0])}
    data: dict = {
        "model": "hazard",
        "description": f"{root.name}: flow hazard study (samosAT, {sim_type}) built from the AvaFrame directory",
        "terrain": {"kind": "dem", "path": str(dem)},
        "release": {"kind": "polygons", "path": str(rel), "density_kg_per_m3": 200.0},
        "effects": effects,
        "numerics": {"t_max_s": 400.0, "stop_kinetic_energy_fraction": 0.01},
        "hazard": {"model": "flow"},
        "ensemble": {"members": int(members), "workers": int(workers), "vary": {
            "effects.samosat.mu": {"distribution": "normal", "std": 0.02, "min": 0.02},
            "release.thickness_m": ({"distribution": "ci95", "min": 0.2 * thickness} if ci95 else
                                    {"distribution": "normal", "std": 0.15 * thickness, "min": 0.2 * thickness}),
        }},
        "output": {"directory": out_dir or f"runout-hazard-flow-{root.name}"},
    }
    thalweg = inputs / "LINES" / "path_aimec.shp"
    if thalweg.is_file():
        data["hazard"]["thalweg"] = str(thalweg)
    if ref is not None:
        data["reference"] = {"directory": str(ref.directory), "resampling": "nearest"}
    return data
