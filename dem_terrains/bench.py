"""Benchmark of the bicubic sampler against ``scipy.interpolate.RectBivariateSpline``.

Both evaluate elevation, gradient and Hessian (six quantities) at the same random points of a smooth
synthetic DEM. The numba sampler is timed after a warm-up call (compile time excluded, reported apart),
best of ``repeats``; scipy does the same job with six ``RectBivariateSpline(kx=3, ky=3).ev`` calls with
derivative orders (0,0), (0,1), (1,0), (0,2), (1,1), (2,0). Note that the two interpolants differ (Keys
cubic convolution vs. an interpolating cubic spline), so ``max_abs_dz_m`` is informative only.
The CLI (``runout bench terrain``) calls :func:`bench_sampler` and prints :func:`format_report`.
"""

from __future__ import annotations

import time

import numba
import numpy as np
from scipy.interpolate import RectBivariateSpline

from dem_terrains.errors import InputError
from dem_terrains.sampler import BicubicSampler

#: Target throughput of the numba sampler on 2 cores (points per second).
TARGET_POINTS_PER_S = 1e7


def synthetic_dem(n: int, spacing_m: float = 5.0) -> np.ndarray:
    """Smooth n x n elevation table (m): a tilted plane with two superposed ridges and a bowl."""
    x = np.arange(n) * spacing_m
    extent = max((n - 1) * spacing_m, spacing_m)
    X, Y = np.meshgrid(x / extent, x / extent)
    return (1500.0 - 600.0 * X + 120.0 * np.sin(2 * np.pi * 3 * X) * np.cos(2 * np.pi * 2 * Y)
            + 300.0 * ((X - 0.5) ** 2 + (Y - 0.5) ** 2))


def _best_time(fn, repeats: int) -> float:
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def bench_sampler(n: int = 1000, points: int = 2_000_000, seed: int = 0, *, repeats: int = 3,
                  scipy_repeats: int = 1, spacing_m: float = 5.0) -> dict:
    """Time the bicubic sampler and scipy on ``points`` random points of an ``n`` x ``n`` DEM.

    Parameters
    ----------
    n : int
        Nodes per side of the synthetic DEM (>= 4).
    points : int
        Number of query points (>= 1).
    seed : int
        Seed of the point generator.
    repeats : int
        Timed repetitions of the numba sampler (best is reported).
    scipy_repeats : int
        Timed repetitions of scipy.
    spacing_m : float
        Grid spacing (m).

    Returns
    -------
    dict
        ``n, points, threads, compile_s, numba_s, numba_points_per_s, scipy_fit_s, scipy_s,
        scipy_points_per_s, speedup, max_abs_dz_m, target_points_per_s, meets_target``.
    """
    for key, value, low in (("n", n, 4), ("points", points, 1), ("repeats", repeats, 1),
                            ("scipy_repeats", scipy_repeats, 1)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
            raise InputError(f"bench_sampler: {key}={value!r} is not allowed; expected an integer >= {low}")
    table = synthetic_dem(n, spacing_m)
    sampler = BicubicSampler(table, x0_m=0.0, y0_m=0.0, spacing_m=spacing_m)
    rng = np.random.default_rng(seed)
    top = (n - 1) * spacing_m
    px = rng.uniform(0.0, top, points)
    py = rng.uniform(0.0, top, points)

    t0 = time.perf_counter()
    sampler.evaluate(px[:16], py[:16])
    compile_s = time.perf_counter() - t0
    result = {}

    def run_numba():
        result["sample"] = sampler.evaluate(px, py)

    numba_s = _best_time(run_numba, repeats)

    t0 = time.perf_counter()
    coords = np.arange(n) * spacing_m
    spline = RectBivariateSpline(coords, coords, table, kx=3, ky=3)  # first axis y (rows), second x
    scipy_fit_s = time.perf_counter() - t0
    orders = ((0, 0), (0, 1), (1, 0), (0, 2), (1, 1), (2, 0))  # z, zx, zy, zxx, zxy, zyy as (dy, dx)

    def run_scipy():
        result["scipy"] = [spline.ev(py, px, dx=a, dy=b) for a, b in orders]

    scipy_s = _best_time(run_scipy, scipy_repeats)
    sample = result["sample"]
    if np.any(sample.status != 0):
        raise RuntimeError("bench_sampler: points outside the synthetic DEM (bug)")
    max_dz = float(np.max(np.abs(sample.z - result["scipy"][0])))
    numba_rate = points / numba_s
    scipy_rate = points / scipy_s
    return dict(n=int(n), points=int(points), threads=int(numba.get_num_threads()), compile_s=compile_s,
                numba_s=numba_s, numba_points_per_s=numba_rate, scipy_fit_s=scipy_fit_s, scipy_s=scipy_s,
                scipy_points_per_s=scipy_rate, speedup=numba_rate / scipy_rate, max_abs_dz_m=max_dz,
                target_points_per_s=TARGET_POINTS_PER_S, meets_target=bool(numba_rate >= TARGET_POINTS_PER_S))


def format_report(result: dict) -> str:
    """Human-readable multi-line report of :func:`bench_sampler`'s result."""
    verdict = "meets" if result["meets_target"] else "MISSES"
    return "\n".join([
        f"bicubic sampler benchmark: {result['n']} x {result['n']} DEM, {result['points']:,} random points, "
        "z + gradient + Hessian",
        f"  numba ({result['threads']} threads): {result['numba_points_per_s']:.3e} points/s "
        f"({result['numba_s']:.3f} s; compile/warm-up {result['compile_s']:.2f} s)",
        f"  scipy RectBivariateSpline.ev x6: {result['scipy_points_per_s']:.3e} points/s "
        f"({result['scipy_s']:.3f} s; fit {result['scipy_fit_s']:.2f} s)",
        f"  speed-up: {result['speedup']:.1f}x; max |z_numba - z_scipy| = {result['max_abs_dz_m']:.2e} m",
        f"  target {result['target_points_per_s']:.0e} points/s: {verdict}",
    ])


def run_benchmark(args) -> dict:
    """``runout bench terrain``: sampler throughput on a 1000 x 1000 DEM against scipy (prints figures)."""
    quick = bool(getattr(args, "quick", False))
    result = bench_sampler(n=200 if quick else 1000, points=200_000 if quick else 2_000_000)
    print(format_report(result))
    return result
