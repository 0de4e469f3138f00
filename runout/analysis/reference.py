"""An AvaFrame reference result: its peak fields on our grid and its ana3AIMEC runout figures.

A reference directory as AvaFrame's benchmarks (and ``examples/avaframe/<case>/reference/<test>/``)
hold it: ``*_ppr.asc|tif`` (peak pressure, kPa), optionally ``*_pfv.*`` (peak velocity, m/s) and
``*_pft.*``, ``aimec/aimec_summary.json`` (runout along ``path_aimec``: ``sRunout``, ``deltaSXY``,
``runoutAngle``...), ``*_desDict.json`` (run time) and ``*_com1DFACfg.ini`` (the release scenario).

The peak rasters are on AvaFrame's remeshed 5 m grid, not on the input DEM's (4.99768 m for Kot and
Gar); :func:`resample_to_terrain` puts them on our node raster with ``rasterio.warp.reproject``
(nearest neighbour by default: thresholded areas keep their cell counts; bilinear on request).
"""

from __future__ import annotations

import configparser
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from runout.errors import InputError


@dataclass
class Reference:
    """A reference result.

    Attributes
    ----------
    directory : Path
    ppr_path, pfv_path : Path or None
        Peak pressure (kPa) and peak velocity (m/s) rasters.
    aimec : dict
        ``aimec/aimec_summary.json`` (empty if absent).
    run_time_s : float or None
        Simulated time at stop (``Avalanche run time [s]`` of the desDict).
    release_scenario : str or None
        ``releaseScenario`` of the com1DFA configuration overrides.
    """

    directory: Path
    ppr_path: Path
    pfv_path: Path | None = None
    aimec: dict = field(default_factory=dict)
    run_time_s: float | None = None
    release_scenario: str | None = None

    @property
    def name(self) -> str:
        return self.directory.name

    @property
    def sim_type(self) -> str | None:
        """AvaFrame's simulation type from the result name ``<rel>_<hash>_<C|D>_<S|M|L>_<simType>_dfa_ppr``:
        ``null`` (no entrainment, no resistance), ``ent``, ``res``, ``entres``; None if not in the name."""
        parts = self.ppr_path.stem.split("_")
        for i, part in enumerate(parts[:-1]):
            if part == "dfa" and i > 0 and parts[i - 1] in SIM_TYPES:
                return parts[i - 1]
        return None

    @property
    def is_null_test(self) -> bool:
        """A null simulation (or a folder named ``*NullTest``): what a model without entrainment and
        resistance represents."""
        return self.sim_type == "null" or (self.sim_type is None and self.name.endswith("NullTest"))

    @property
    def volume_class(self) -> str | None:
        """The samosAT friction set com1DFA used (``S``, ``M``, ``L`` of the result name), if any."""
        parts = self.ppr_path.stem.split("_")
        for i, part in enumerate(parts[:-1]):
            if part == "dfa" and i > 1 and parts[i - 2] in ("S", "M", "L"):
                return parts[i - 2]
        return None

    @property
    def runout_angle_deg(self) -> float | None:
        v = self.aimec.get("runoutAngle")
        return float(v) if v is not None else None

    def max_speed_mps(self, density_kg_per_m3: float = 200.0) -> float | None:
        """Largest peak velocity: ``pfvFieldMax`` of the AIMEC summary, else the pfv raster's maximum,
        else from the peak pressure, sqrt(1000 ppr_max / rho)."""
        if "pfvFieldMax" in self.aimec:
            return float(self.aimec["pfvFieldMax"])
        if self.pfv_path is not None:
            return float(np.nanmax(read_raster(self.pfv_path)[0]))
        ppr = self.aimec.get("pprFieldMax")
        if ppr is None:
            ppr = float(np.nanmax(read_raster(self.ppr_path)[0]))
        return math.sqrt(1000.0 * float(ppr) / density_kg_per_m3)

    def summary(self, density_kg_per_m3: float = 200.0) -> dict:
        keys = ("sRunout", "deltaSXY", "zRelease", "zRunout", "deltaZ", "runoutAngle", "pprFieldMax",
                "pfvFieldMax", "pftFieldMax")
        out = {k: float(self.aimec[k]) for k in keys if k in self.aimec}
        out.update({"directory": str(self.directory), "ppr": self.ppr_path.name,
                    "max_speed_mps": self.max_speed_mps(density_kg_per_m3), "run_time_s": self.run_time_s,
                    "release_scenario": self.release_scenario, "sim_type": self.sim_type,
                    "null_test": self.is_null_test, "volume_class": self.volume_class})
        return out


#: AvaFrame's simulation types (com1DFA simTypeList)
SIM_TYPES = ("null", "ent", "res", "entres", "available")


def non_null_warning(reference) -> str | None:
    """The warning a report carries when it compares with a reference that is not a null simulation."""
    if reference is None or reference.is_null_test:
        return None
    what = {"res": "forest resistance and detrainment", "ent": "entrainment",
            "entres": "entrainment and forest resistance"}.get(reference.sim_type, "processes")
    return (f"WARNING: reference {reference.name} is a {reference.sim_type or 'non-null'} simulation ({what}), "
            "not a null test; compared because it was named explicitly")


def _one(directory: Path, pattern: str, required: bool) -> Path | None:
    found = sorted(p for p in directory.glob(pattern) if p.suffix.lower() in (".asc", ".tif", ".tiff"))
    if not found:
        if required:
            raise InputError(f"reference directory {directory}: no {pattern} raster (.asc or .tif) in it")
        return None
    return found[0]


def read_reference(directory: str | Path) -> Reference:
    """Read an AvaFrame reference directory (see the module docstring)."""
    directory = Path(directory)
    if not directory.is_dir():
        raise InputError(f"reference directory {directory}: not a directory")
    ppr = _one(directory, "*_ppr.*", True)
    pfv = _one(directory, "*_pfv.*", False)
    aimec = {}
    summary = directory / "aimec" / "aimec_summary.json"
    if summary.is_file():
        try:
            aimec = json.loads(summary.read_text())
        except json.JSONDecodeError as exc:
            raise InputError(f"{summary}: invalid JSON: {exc}") from None
    run_time = None
    for des in sorted(directory.glob("*_desDict.json")):
        try:
            data = json.loads(des.read_text())
            run_time = float(data["Simulation Parameters"]["Avalanche run time [s]"])
        except (json.JSONDecodeError, KeyError, TypeError, ValueError):
            pass
    scenario = None
    for ini in sorted(directory.glob("*_com1DFACfg.ini")):
        cfg = configparser.ConfigParser(strict=False, interpolation=None)
        try:
            cfg.read(ini)
            scenario = cfg.get("INPUT", "releaseScenario", fallback=None)
        except configparser.Error:
            pass
    return Reference(directory=directory, ppr_path=ppr, pfv_path=pfv, aimec=aimec, run_time_s=run_time,
                     release_scenario=scenario.strip() if scenario else None)


def read_raster(path: Path) -> tuple[np.ndarray, object, object]:
    """Band 1 (float64, NaN at nodata), transform and CRS of a raster file."""
    import rasterio
    from rasterio.errors import RasterioError

    try:
        with rasterio.Env(AAIGRID_DATATYPE="Float64"):
            with rasterio.open(path) as src:
                data = src.read(1, out_dtype=np.float64)
                if src.nodata is not None and np.isfinite(src.nodata):
                    data[data == src.nodata] = np.nan
                return data, src.transform, src.crs if src.crs else None
    except RasterioError as exc:
        raise InputError(f"reference raster {path} cannot be read: {exc}") from None


RESAMPLING = ("nearest", "bilinear")


def resample_to_terrain(path: Path, terrain, resampling: str = "nearest") -> np.ndarray:
    """A reference raster on the terrain's node raster (values at nodes, NaN where it has none).

    ``rasterio.warp.reproject`` from the reference's transform to the terrain's node transform. Rasters
    without a CRS (AvaFrame's ASCII output) are taken to be in the terrain's CRS.
    """
    from rasterio.crs import CRS
    from rasterio.warp import Resampling, reproject

    from dem_terrains.raster import raster_to_nodes

    if resampling not in RESAMPLING:
        raise InputError(f"resampling {resampling!r}: allowed: {', '.join(RESAMPLING)}")
    data, transform, crs = read_raster(path)
    dst_crs = terrain.crs if terrain.crs is not None else CRS.from_epsg(3857)
    src_crs = crs if crs is not None else dst_crs
    out = np.full(terrain.shape, np.nan)
    reproject(data, out, src_transform=transform, src_crs=src_crs, dst_transform=terrain.transform,
              dst_crs=dst_crs, src_nodata=np.nan, dst_nodata=np.nan,
              resampling=getattr(Resampling, resampling))
    return raster_to_nodes(out)
