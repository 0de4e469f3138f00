r"""The α–β model: a statistical runout estimate from the profile of an avalanche path.

Lied & Bakkehøi (1980) and Bakkehøi, Domaas & Lied (1983) regressed the runout angle α of extreme
avalanches (the angle of the line from the top of the path to the end of the runout) on topographic
variables of the path profile z(s) (s: horizontal distance from the top):

.. math::
    \alpha_j = k_1 \beta + k_2 z'' + k_3 H_0 + k_4 + j\,\mathrm{SD}, \qquad j \in \{-2, -1, 0, +1\}

with

* β: angle of the line from the top of the profile to the *β point*, the first profile point (below the
  split point, when one is given) where the slope falls below 10° and stays below it for at least
  ``ds_min_m`` (30 m) further down (AvaFrame com2AB's rule);
* z'' (1/m) and H_0 (m): second derivative and height range of the least-squares parabola
  z ≈ a s² + b s + c over the whole profile (z'' = 2a);
* SD: the standard deviation of the regression residuals; α − SD, α − 2 SD are the longer runouts (a
  runout shorter than that of α − SD has a probability of about 84 % under the normal residuals).

The runout point of an angle α is the first crossing beyond the split point of the line
z = z(0) − s tan α with the profile (interpolated linearly between profile points).

Regression sets (:data:`PARAMETER_SETS`):

* ``norway``: Lied & Bakkehøi (1980), 111 Norwegian paths: α = 0.96 β − 1.4°, SD = 2.3° (R = 0.92).
* ``austria``: AvaFrame com2AB's default, calibrated for avalanches in the Austrian Alps (AvaFrame
  documentation ``docs/moduleCom2AB.rst``; coefficients of ``com2AB/com2ABCfg.ini`` [ABSETUP], commit
  21e4b94 of github.com/avaframe/AvaFrame): k1 = 1.05, k2 = −3130 m, k3 = 0, k4 = −2.38°, SD = 1.25°.
* ``austria_small``: the same source's set for small avalanches (``smallAva = True``): k1 = 0.933,
  k2 = 0, k3 = 0.0088 °/m, k4 = −5.02°, SD = 2.36°.

The profile is the path polyline resampled at equal steps of at most ``step_m`` (10 m, AvaFrame's
``distance``) with z from the terrain's surface (our bicubic DEM sampler; AvaFrame interpolates
bilinearly), reversed if it runs uphill.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from runout.errors import InputError

#: slope angle below which the β point lies (degrees)
BETA_SLOPE_DEG = 10.0


@dataclass(frozen=True)
class ABParameters:
    """Coefficients of an α–β regression (α in degrees; k2 in degree·m, k3 in degree/m)."""

    name: str
    k1: float
    k2: float
    k3: float
    k4: float
    sd_deg: float
    source: str

    def alpha_deg(self, beta_deg: float, z2_per_m: float = 0.0, h0_m: float = 0.0) -> float:
        """α = k1 β + k2 z'' + k3 H0 + k4 (degrees)."""
        return self.k1 * beta_deg + self.k2 * z2_per_m + self.k3 * h0_m + self.k4


PARAMETER_SETS = {
    "norway": ABParameters("norway", 0.96, 0.0, 0.0, -1.4, 2.3,
                           "Lied & Bakkehoi (1980), J. Glaciol. 26(94), 165-177: 111 Norwegian paths"),
    "austria": ABParameters("austria", 1.05, -3130.0, 0.0, -2.38, 1.25,
                            "AvaFrame com2AB default (Austrian Alps), com2ABCfg.ini [ABSETUP]"),
    "austria_small": ABParameters("austria_small", 0.933, 0.0, 0.0088, -5.02, 2.36,
                                  "AvaFrame com2AB small avalanches (smallAva), com2ABCfg.ini [ABSETUP]"),
}

#: the multiples j of SD reported (α_j = α + j SD)
SD_STEPS = (-2, -1, 0, 1)


def parameter_set(name: str) -> ABParameters:
    """The regression set ``name`` (see :data:`PARAMETER_SETS`)."""
    try:
        return PARAMETER_SETS[name]
    except KeyError:
        raise InputError(f"alpha-beta parameter set {name!r}: allowed: {', '.join(PARAMETER_SETS)}") from None


@dataclass
class Profile:
    """A path profile: horizontal distance ``s`` from the top, map ``x``, ``y`` and elevation ``z`` (m)."""

    s: np.ndarray
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    name: str = "path"


def resample_line(xy, step_m: float = 10.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points at equal horizontal steps of at most ``step_m`` along a polyline (ends kept)."""
    xy = np.asarray(xy, dtype=float)[:, :2]
    keep = np.concatenate([[True], np.any(np.diff(xy, axis=0) != 0, axis=1)])
    xy = xy[keep]
    if len(xy) < 2:
        raise InputError("an alpha-beta path needs at least two distinct vertices")
    cum = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
    n = math.ceil(cum[-1] / step_m) + 1
    s = np.linspace(0.0, cum[-1], n)
    return s, np.interp(s, cum, xy[:, 0]), np.interp(s, cum, xy[:, 1])


def profile_on_terrain(terrain, xy, step_m: float = 10.0, name: str = "path") -> Profile:
    """The profile of the polyline ``xy`` on ``terrain`` (reversed if its end is higher than its start).

    Raises
    ------
    InputError
        If a profile point lies outside the terrain or on nodata.
    """
    s, x, y = resample_line(xy, step_m)
    z = np.asarray(terrain.surface.elevation(x, y), dtype=float)
    if not np.all(np.isfinite(z)):
        raise InputError(f"alpha-beta path {name!r} leaves the DEM or crosses nodata")
    if z[-1] > z[0]:
        x, y, z = x[::-1], y[::-1], z[::-1]
    return Profile(s=s, x=x, y=y, z=z, name=name)


def beta_index(s: np.ndarray, z: np.ndarray, s_split: float = 0.0, ds_min_m: float = 30.0,
               beta_slope_deg: float = BETA_SLOPE_DEG) -> int:
    """Index of the β point: the first point beyond ``s_split`` whose incoming segment slopes at most
    ``beta_slope_deg`` and after which the segments keep doing so for at least ``ds_min_m``.

    Raises
    ------
    InputError
        If no point qualifies.
    """
    ds = np.diff(s)
    slope = np.degrees(np.arctan2(z[:-1] - z[1:], ds))          # slope of the segment ending at point i+1
    flat = np.concatenate([[False], slope <= beta_slope_deg])     # flat[i]: the segment into point i
    n = len(s)
    for i in range(1, n):
        if not flat[i] or s[i] <= s_split:
            continue
        k = i
        while k + 1 < n and flat[k + 1] and s[k] - s[i] < ds_min_m:
            k += 1
        if s[k] - s[i] >= ds_min_m:
            return i
    raise InputError(f"no beta point: the profile never stays below {beta_slope_deg} deg for {ds_min_m} m "
                     "beyond the split point (check the path and the split point)")


def quadratic_fit(s: np.ndarray, z: np.ndarray) -> tuple[float, float]:
    """z'' (1/m) and H0 (m) of the least-squares parabola of the profile (H0: max - min over s)."""
    a, b, c = np.polyfit(s, z, 2)
    fit = (a * s + b) * s + c
    return 2.0 * a, float(fit.max() - fit.min())


def crossing_s(s: np.ndarray, z: np.ndarray, angle_deg: float, s_after: float) -> float:
    """First s > ``s_after`` where the line z(0) - s tan(angle) meets the profile (linear), else NaN."""
    d = (z[0] - s * math.tan(math.radians(angle_deg))) - z     # line minus terrain
    for i in range(len(s) - 1):
        if s[i + 1] <= s_after:
            continue
        if d[i] == 0.0 and s[i] > s_after:
            return float(s[i])
        if d[i] * d[i + 1] < 0.0 or d[i + 1] == 0.0:
            t = d[i] / (d[i] - d[i + 1])
            sc = float(s[i] + t * (s[i + 1] - s[i]))
            if sc > s_after:
                return sc
    return float("nan")


@dataclass
class ABResult:
    """α–β result on one profile (angles in degrees, lengths in m, map coordinates)."""

    name: str
    parameter_set: str
    beta_deg: float
    s_beta_m: float
    z_beta_m: float
    z2_per_m: float
    h0_m: float
    s_split_m: float
    alpha_deg: float
    sd_deg: float
    points: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in ("name", "parameter_set", "beta_deg", "s_beta_m", "z_beta_m",
                                                "z2_per_m", "h0_m", "s_split_m", "alpha_deg", "sd_deg")} | \
            {"points": self.points}


def _label(j: int) -> str:
    return "alpha" if j == 0 else f"alpha{j:+d}sd"


def alpha_beta(profile: Profile, params: ABParameters, *, s_split: float = 0.0,
               ds_min_m: float = 30.0) -> ABResult:
    """The α–β estimate on ``profile`` (module docstring): β point, α_j and their runout points.

    ``points`` maps ``alpha``, ``alpha-1sd``, ``alpha-2sd``, ``alpha+1sd`` to the angle, the station s
    on the profile, the map x, y and z of the runout point (NaN where the line leaves the profile).
    """
    s, z = profile.s, profile.z
    ib = beta_index(s, z, s_split, ds_min_m)
    beta = math.degrees(math.atan2(z[0] - z[ib], s[ib]))
    z2, h0 = quadratic_fit(s, z)
    alpha = params.alpha_deg(beta, z2, h0)
    points = {}
    for j in SD_STEPS:
        a = alpha + j * params.sd_deg
        sc = crossing_s(s, z, a, s_split)
        ok = np.isfinite(sc)
        points[_label(j)] = {
            "angle_deg": a, "s_m": sc,
            "x_m": float(np.interp(sc, s, profile.x)) if ok else float("nan"),
            "y_m": float(np.interp(sc, s, profile.y)) if ok else float("nan"),
            "z_m": float(np.interp(sc, s, z)) if ok else float("nan"),
        }
    return ABResult(name=profile.name, parameter_set=params.name, beta_deg=beta, s_beta_m=float(s[ib]),
                    z_beta_m=float(z[ib]), z2_per_m=z2, h0_m=h0, s_split_m=float(s_split), alpha_deg=alpha,
                    sd_deg=params.sd_deg, points=points)


def split_station(profile: Profile, point_xy) -> float:
    """Station of the profile point nearest to a split point (AvaFrame snaps it onto the path)."""
    d = np.hypot(profile.x - point_xy[0], profile.y - point_xy[1])
    return float(profile.s[int(np.argmin(d))])


def read_lines(path: str | Path) -> list[tuple[str, np.ndarray]]:
    """Every line of a (multi-)line shapefile or GeoJSON: (name, vertices)."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: path file not found")
    out = []
    if path.suffix.lower() == ".shp":
        import shapefile

        try:
            with shapefile.Reader(str(path)) as reader:
                names = [f[0] for f in reader.fields[1:]]
                for k, sr in enumerate(reader.iterShapeRecords()):
                    if not sr.shape.points:
                        continue
                    rec = dict(zip(names, sr.record))
                    name = rec.get("Name") or rec.get("name") or f"path{k}"
                    parts = list(sr.shape.parts) + [len(sr.shape.points)]
                    out.append((str(name), np.asarray(sr.shape.points[parts[0]:parts[1]], dtype=float)))
        except shapefile.ShapefileException as exc:
            raise InputError(f"{path}: cannot read shapefile: {exc}") from None
    else:
        import json

        try:
            data = json.loads(path.read_text())
        except json.JSONDecodeError as exc:
            raise InputError(f"{path}: invalid JSON: {exc}") from None
        for k, feature in enumerate(data.get("features", [data])):
            geom = feature.get("geometry", feature)
            name = (feature.get("properties") or {}).get("name", f"path{k}")
            if geom.get("type") == "LineString":
                out.append((str(name), np.asarray(geom["coordinates"], dtype=float)))
    if not out:
        raise InputError(f"{path}: no line in it")
    return out


def read_points(path: str | Path) -> np.ndarray:
    """The points of a point shapefile (AvaFrame ``Inputs/POINTS/splitPoint.shp``), shape (n, 2)."""
    import shapefile

    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: split point file not found")
    try:
        with shapefile.Reader(str(path)) as reader:
            pts = [p[:2] for shape in reader.shapes() for p in shape.points]
    except shapefile.ShapefileException as exc:
        raise InputError(f"{path}: cannot read shapefile: {exc}") from None
    if not pts:
        raise InputError(f"{path}: no point in it")
    return np.asarray(pts, dtype=float)


def alpha_beta_on_terrain(terrain, lines, params: ABParameters, *, split_points=None, step_m: float = 10.0,
                          ds_min_m: float = 30.0) -> list[tuple[Profile, ABResult]]:
    """α–β on every line ``(name, vertices)``; each uses the split point nearest to its profile."""
    out = []
    for name, xy in lines:
        prof = profile_on_terrain(terrain, xy, step_m, name)
        s_split = 0.0
        if split_points is not None and len(split_points):
            d = [np.min(np.hypot(prof.x - p[0], prof.y - p[1])) for p in split_points]
            s_split = split_station(prof, split_points[int(np.argmin(d))])
        out.append((prof, alpha_beta(prof, params, s_split=s_split, ds_min_m=ds_min_m)))
    return out
