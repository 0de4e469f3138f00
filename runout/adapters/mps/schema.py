"""The scene schema of the ``mps`` model: cases, fluid, numerics, output and the cross-key checks.

A scene names a case (``[case] kind = ...``), the fluid, the effects and the numerics::

    model = "mps"
    [case]       kind = "dam_break", dimension = 2, column_width_m = 0.146, ...
    [fluid]      density_kg_per_m3 = 1000.0, viscosity_pa_s = 1e-3
    [effects.gravity]  [effects.pressure]  [effects.viscosity]  [effects.collision]
    [numerics]   l0_m = 0.0073, t_end_s = 0.4, ...
    [output]     directory = "runout-output", figures = true, frames = true, snapshots = 3
"""

from __future__ import annotations

from runout.adapters.mps.effects import EFFECTS, VISCOUS_STRESS
from runout.scene.common import OUTPUT, scene_schema
from runout.scene.terrain import release_spec, terrain_spec
from runout.schema import Array, Boolean, Integer, Number, OneOf, Section, String, Table

_DIM = Integer("space dimension (2: a vertical slice, 3: full)", minimum=2, maximum=3, default=2)
_POS = {"exclusive_minimum": 0}


def _len(doc: str, **kw) -> Number:
    return Number(doc, **{**_POS, **kw})


CASES = {
    "hydrostatic": Table({
        "dimension": _DIM,
        "tank_width_m": _len("inner width of the tank (m)", default=0.2),
        "water_depth_m": _len("still-water depth H (m)", default=0.2),
        "tank_depth_m": _len("inner extent across the tank, 3-D only (m)", optional=True),
        "wall_height_m": _len("height of the tank walls (m); default H + 4 l0", optional=True),
    }, "still water in an open tank: p = rho g (H - y)"),
    "dam_break": Table({
        "dimension": _DIM,
        "column_width_m": _len("width a of the water column (m)", default=0.146),
        "column_height_m": _len("height of the water column, 2a in the classic case (m)", default=0.292),
        "tank_length_m": _len("length of the tank, 4a in the classic case (m)", default=0.584),
        "tank_height_m": _len("height of the tank walls (m); default column height + 4 l0", optional=True),
        "tank_depth_m": _len("inner extent across the tank, 3-D only (m)", optional=True),
    }, "collapse of a water column (Martin & Moyce 1952; Koshizuka & Oka 1996)"),
    "couette": Table({
        "dimension": _DIM,
        "gap_m": _len("distance L between the plates (m)", default=0.02),
        "length_m": _len("periodic length along the flow (m)", default=0.01),
        "width_m": _len("periodic width across the flow, 3-D only (m)", optional=True),
        "wall_speed_m_per_s": Number("speed u0 of the upper plate from t = 0 (m/s)", default=0.01),
    }, "transient Couette flow between plates, periodic along the flow"),
    "poiseuille": Table({
        "dimension": _DIM,
        "gap_m": _len("distance L between the plates (m)", default=0.02),
        "length_m": _len("periodic length along the flow (m)", default=0.01),
        "width_m": _len("periodic width across the flow, 3-D only (m)", optional=True),
    }, "body-force Poiseuille flow (the gravity effect is the force F along +x)"),
    "film": Table({
        "dimension": _DIM,
        "thickness_m": _len("film thickness h, normal to the bed (m)", default=0.02),
        "length_m": _len("periodic length along the slope (m)", default=0.01),
        "width_m": _len("periodic width across the slope, 3-D only (m)", optional=True),
        "slope_deg": Number("slope angle theta (degrees)", exclusive_minimum=0, exclusive_maximum=90, default=30.0),
    }, "film on an infinite incline (periodic along the slope), slope-aligned axes"),
    "glide_box": Table({
        "dimension": _DIM,
        "box_length_m": _len("inner length of the box along the slope (m)", default=0.08),
        "box_width_m": _len("inner width of the box across the slope, 3-D (m)", default=0.064),
        "box_depth_m": _len("height of the box walls normal to the bed (m)", default=0.015),
        "block_length_m": _len("snow block length along the slope (m)", default=0.06),
        "block_width_m": _len("snow block width across the slope, 3-D (m)", default=0.056),
        "block_height_m": _len("snow block height normal to the bed (m)", default=0.012),
        "slope_deg": Number("tilt of the box (degrees)", exclusive_minimum=0, exclusive_maximum=90, default=30.0),
        "upslope_gap_m": Number("gap between the upper box wall and the block (m); default: centred",
                                minimum=0, optional=True),
    }, "the paper's glide box (physics.md 4.3); 2-D is the slice along the slope through the centre"),
    "grid": Table({
        "dimension": _DIM,
        "xmin_m": Number("window on the grid: lower x (m)"),
        "xmax_m": Number("window on the grid: upper x (m)"),
        "ymin_m": Number("window on the grid: lower y (m)"),
        "ymax_m": Number("window on the grid: upper y (m)"),
        "profile_start_m": Array(Number(), "2-D: start (x, y) of the profile line on the grid (m)",
                                 length=2, optional=True),
        "profile_end_m": Array(Number(), "2-D: end (x, y) of the profile line on the grid (m)",
                               length=2, optional=True),
        "wall_margin_m": Number("terrain wall particles within this distance of the fluid (m); "
                                "default 12 l0", exclusive_minimum=0, optional=True),
        "wall_update_steps": Integer("grow the terrain wall band every this many steps", minimum=1,
                                     default=10),
    }, "fluid seeded from the release depth on a Landlab grid, on a terrain wall"),
}


def _case_spec() -> OneOf:
    variants = {k: v.extend(checks=(_case_checker(k),)) for k, v in CASES.items()}
    return OneOf(variants, "the geometry that is simulated")


def _case_checker(kind: str):
    def check(section: Section, path: str, ctx) -> None:
        _case_checks(kind, section, path, ctx)

    return check


def _case_checks(kind: str, section: Section, path: str, ctx) -> None:
    three = section.dimension == 3
    for key in ("tank_depth_m", "width_m"):
        if key in section:
            if three and section[key] is None:
                raise ctx.error(f"{path}.{key}", f"missing required key for dimension = 3 ({key})")
            if not three and section[key] is not None:
                raise ctx.error(f"{path}.{key}", f"{section[key]!r}: only used with dimension = 3")
    if kind == "grid":
        for lo, hi in (("xmin_m", "xmax_m"), ("ymin_m", "ymax_m")):
            if section[lo] >= section[hi]:
                raise ctx.error(f"{path}.{hi}", f"{section[hi]!r}: must be > {lo} = {section[lo]!r}")
        has_line = section.profile_start_m is not None and section.profile_end_m is not None
        if not three and not has_line:
            raise ctx.error(f"{path}.profile_start_m", "missing required key for dimension = 2 "
                                                       "(profile_start_m and profile_end_m: the 2-D slice)")
        if three and (section.profile_start_m is not None or section.profile_end_m is not None):
            raise ctx.error(f"{path}.profile_start_m", "only used with dimension = 2")


FLUID = Table({
    "density_kg_per_m3": Number("density rho (kg/m^3)", exclusive_minimum=0, default=1000.0),
    "viscosity_pa_s": Number("Newtonian dynamic viscosity mu (Pa s); not with [effects.bingham]",
                             exclusive_minimum=0, optional=True),
}, "the fluid")

NUMERICS = Table({
    "l0_m": Number("particle spacing l0 (m)", exclusive_minimum=0),
    "t_end_s": Number("simulated time (s)", exclusive_minimum=0),
    "dt_max_s": Number("largest time step (s): the accuracy limit of creeping flow", exclusive_minimum=0,
                       default=1e-3),
    "dt_initial_s": Number("first time step (s); default dt_max_s", exclusive_minimum=0, optional=True),
    "courant": Number("Courant number |u|max dt / l0", exclusive_minimum=0, maximum=0.2, default=0.2),
    "viscosity": String("viscous update: explicit while the diffusion number allows (auto), or forced",
                        choices=("auto", "explicit", "implicit"), default="auto"),
    "diffusion_number": Number("largest nu dt / l0^2 of explicit viscosity", exclusive_minimum=0, maximum=1,
                               default=0.2),
    "pressure_tolerance": Number("relative residual of the pressure solve", exclusive_minimum=0,
                                 maximum=1e-2, default=1e-8),
    "viscosity_tolerance": Number("relative residual of the implicit viscous solve", exclusive_minimum=0,
                                  maximum=1e-2, default=1e-10),
    "max_iterations": Integer("iteration limit of the linear solvers", minimum=10, default=5000),
    "solver": String("linear solver: Jacobi CG, CG + smoothed-aggregation AMG, or by size",
                     choices=("auto", "cg", "amg"), default="auto"),
    "amg_threshold": Integer("'auto' uses AMG from this many unknowns", minimum=100, default=5000),
    "re_number_density": Number("radius of influence of number density and gradient / l0", minimum=1.5,
                                maximum=4.0, default=2.1),
    "re_laplacian": Number("radius of influence of the Laplacian / l0", minimum=1.5, maximum=5.0, default=3.1),
    "skin_ratio": Number("Verlet skin of the neighbour list / l0", minimum=0, maximum=2, default=0.8),
    "checkpoint_interval_steps": Integer("write a checkpoint every this many steps (0: none)", minimum=0,
                                         default=0),
    "frame_interval_s": Number("simulated time between VTK frames (s); default t_end / 50",
                               exclusive_minimum=0, optional=True),
    "settling_steps": Integer("settling steps before release (velocity reset after each)", minimum=0,
                              default=0),
    "settling_dt_s": Number("time step of the settling steps (s); default dt_max_s / 1000",
                            exclusive_minimum=0, optional=True),
    "threads": Integer("threads of the particle kernels (0: all for large runs, 1 below 5000 particles)",
                       minimum=0, default=0),
}, "numerical settings")

MPS_OUTPUT = OUTPUT.extend({
    "frames": Boolean("write VTK frames and the .pvd series", default=True),
    "snapshots": Integer("number of PNG snapshots, evenly spaced in time (with figures = true)", minimum=0,
                         default=3),
})


def _scene_checks(section: Section, path: str, ctx) -> None:
    """Checks across sections that no single effect owns (those are the effects' ``check_scene``)."""
    case = section.case
    grid = case.kind == "grid"
    for key in ("terrain", "release"):
        if grid and section[key] is None:
            raise ctx.error(key, f"missing required table [{key}] for case kind = 'grid'")
        if not grid and section[key] is not None:
            raise ctx.error(key, f"only used with case kind = 'grid' (this case is {case.kind!r})")
    reader = EFFECTS.slots()[VISCOUS_STRESS]
    if reader not in section.effects and section.fluid.viscosity_pa_s is not None:
        raise ctx.error("fluid.viscosity_pa_s", f"set, but [effects.{reader}] is absent (add it or remove "
                                                "the key)")
    num = section.numerics
    if num.re_number_density > num.re_laplacian:
        raise ctx.error("numerics.re_number_density", f"{num.re_number_density!r}: must be <= re_laplacian "
                                                      f"= {num.re_laplacian!r}")


SCHEMA = scene_schema("mps", EFFECTS, {
    "case": _case_spec(),
    "fluid": FLUID,
    "numerics": NUMERICS,
    "terrain": terrain_spec(default_kind=None, optional=True),
    "release": release_spec(optional=True),
    "output": MPS_OUTPUT,
}).extend(checks=(_scene_checks,))
