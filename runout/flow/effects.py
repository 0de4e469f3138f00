r"""The effects of the flow model: a registry of objects that fill the kernel parameters and fields.

A scene switches an effect on with ``[effects.NAME]``; absent means off (its switch in the parameter
vector stays 0 and the kernel skips its branch). Exactly one friction law is required:

* ``coulomb_friction``: :math:`\tau = \mu\sigma`;
* ``voellmy``: :math:`\tau = \mu\sigma + \rho g |U|^2/\xi`;
* ``samosat``: AvaFrame's default law (com1DFA documentation, "Friction models: samosAT"):
  :math:`\tau = \tau_0 + \mu\,\sigma\,(1 + R_{s0}/(R_{s0} + R_s)) + \rho |U|^2 / (\ln(\max(h/R, 1))/\kappa + B)^2`,
  :math:`R_s = \rho|U|^2/(\sigma + p_0)`, p0 = 0.001 Pa; parameter sets small (μ = 0.22), medium (0.17) and
  large (0.155), all with R_s0 = 0.222, κ = 0.43, R = 0.05 m, B = 4.13, τ0 = 0; ``auto`` picks small below a
  release volume of 25 000 m³, medium below 60 000 m³, large above (AvaFrame ``samosATAuto``,
  com1DFACfg.ini ``volClassSmall``/``volClassMedium``).

σ = ρ h c (g + κ_n) with the centrifugal term κ_n = uᵀ∇∇z u only when ``curvature`` is on.
``entrainment``: erosion rate q = τ_b |U| / e_b (kg m⁻² s⁻¹; com1DFA's erosion-energy form, e_b = 5000 J/kg,
ρ_ent = 100 kg/m³); the entrained snow joins at rest (momentum conserved). ``resistance``: forest drag
τ_res = ρ c_res h |U|² inside the RES polygons (c_res in 1/m, AvaFrame's cResH = 0.01 1/m).
"""

from __future__ import annotations

import numpy as np

from runout.effects import EffectRegistry
from runout.errors import InputError
from runout.flow import kernels as K
from runout.scene.schema import FilePath, Number, String, Table

EFFECTS = EffectRegistry("flow")

#: friction laws: exactly one must be listed
FRICTION_LAWS = ("coulomb_friction", "voellmy", "samosat")

#: samosAT parameter sets (AvaFrame com1DFACfg.ini: musamosat, musamosatsmall, musamosatmedium, ...)
SAMOSAT_SETS = {
    "small": {"mu": 0.22, "tau0_pa": 0.0, "rs0": 0.222, "kappa": 0.43, "r_m": 0.05, "b": 4.13},
    "medium": {"mu": 0.17, "tau0_pa": 0.0, "rs0": 0.222, "kappa": 0.43, "r_m": 0.05, "b": 4.13},
    "large": {"mu": 0.155, "tau0_pa": 0.0, "rs0": 0.222, "kappa": 0.43, "r_m": 0.05, "b": 4.13},
}
#: samosATAuto release-volume classes (m³)
VOLUME_SMALL_M3, VOLUME_MEDIUM_M3 = 25000.0, 60000.0


def samosat_set_for_volume(volume_m3: float) -> str:
    """The parameter set ``samosATAuto`` chooses for a release volume."""
    if volume_m3 < VOLUME_SMALL_M3:
        return "small"
    if volume_m3 < VOLUME_MEDIUM_M3:
        return "medium"
    return "large"


class FlowEffect:
    """Base of the flow effects: ``pack(params, context)`` writes the kernel parameters."""

    def __init__(self, params):
        self.params = params

    def pack(self, params: np.ndarray, context: dict) -> None:  # pragma: no cover - overridden
        raise NotImplementedError

    def describe(self, context: dict) -> dict:
        return dict(self.params.items())


@EFFECTS.register("coulomb_friction", Table({
    "mu": Number("Coulomb coefficient mu = tan(friction angle) (-)", minimum=0.0),
}), "Coulomb friction tau = mu sigma")
class CoulombFriction(FlowEffect):
    def pack(self, params, context):
        params[K.P_LAW] = K.LAW_COULOMB
        params[K.P_MU] = self.params.mu


@EFFECTS.register("voellmy", Table({
    "mu": Number("dry-friction coefficient mu (-)", minimum=0.0),
    "xi_m_per_s2": Number("turbulence coefficient xi (m/s^2)", exclusive_minimum=0.0),
}), "Voellmy friction tau = mu sigma + rho g |U|^2 / xi")
class Voellmy(FlowEffect):
    def pack(self, params, context):
        params[K.P_LAW] = K.LAW_VOELLMY
        params[K.P_MU] = self.params.mu
        params[K.P_XI] = self.params.xi_m_per_s2


@EFFECTS.register("samosat", Table({
    "parameter_set": String("samosAT calibration: small, medium, large, or auto (by release volume, as "
                            "AvaFrame samosATAuto)", choices=("auto", "small", "medium", "large"),
                            default="auto"),
    "mu": Number("override of the set's mu (-)", minimum=0.0, optional=True),
    "tau0_pa": Number("override of the yield stress tau0 (Pa)", minimum=0.0, optional=True),
    "rs0": Number("override of Rs0 (-)", exclusive_minimum=0.0, optional=True),
    "kappa": Number("override of the von Karman constant kappa (-)", exclusive_minimum=0.0, optional=True),
    "r_m": Number("override of the roughness length R (m)", exclusive_minimum=0.0, optional=True),
    "b": Number("override of the constant B (-)", exclusive_minimum=0.0, optional=True),
}), "AvaFrame's samosAT friction law with its small/medium/large/auto parameter sets")
class SamosAT(FlowEffect):
    def values(self, context: dict) -> tuple[str, dict]:
        name = self.params.parameter_set
        if name == "auto":
            name = samosat_set_for_volume(context["release_volume_m3"])
        vals = dict(SAMOSAT_SETS[name])
        for key in vals:
            if self.params[key] is not None:
                vals[key] = float(self.params[key])
        return name, vals

    def pack(self, params, context):
        _, v = self.values(context)
        params[K.P_LAW] = K.LAW_SAMOSAT
        params[K.P_MU] = v["mu"]
        params[K.P_TAU0] = v["tau0_pa"]
        params[K.P_RS0] = v["rs0"]
        params[K.P_KAPPA] = v["kappa"]
        params[K.P_RLEN] = v["r_m"]
        params[K.P_BCONST] = v["b"]

    def describe(self, context):
        name, vals = self.values(context)
        return {"parameter_set": name, **vals}


@EFFECTS.register("curvature", Table({}), "centrifugal term in the normal stress, sigma = rho h c (g + u.Hz.u)")
class Curvature(FlowEffect):
    def pack(self, params, context):
        params[K.P_CURV] = 1.0


@EFFECTS.register("entrainment", Table({
    "path": FilePath("erodible-snow polygons (AvaFrame Inputs/ENT/*.shp or GeoJSON); absent: "
                     "thickness_m everywhere, or the grid field snow__erodible_depth",
                     suffixes=(".shp", ".geojson", ".json"), optional=True),
    "thickness_m": Number("erodible snow thickness (m), overriding the polygon attribute", minimum=0.0,
                          optional=True),
    "attribute": String("polygon attribute with the thickness", default="thickness"),
    "density_kg_per_m3": Number("density of the erodible snow rho_ent (kg/m^3)", exclusive_minimum=0.0,
                                default=100.0),
    "erosion_energy_j_per_kg": Number("erosion energy e_b (J/kg)", exclusive_minimum=0.0, default=5000.0),
}), "entrainment of erodible snow, rate tau_b |U| / e_b (com1DFA)")
class Entrainment(FlowEffect):
    def pack(self, params, context):
        params[K.P_ENT] = 1.0
        params[K.P_EB] = self.params.erosion_energy_j_per_kg

    def mass_per_area(self, terrain) -> np.ndarray:
        """Erodible snow mass per horizontal area at nodes (kg/m²): rho_ent h_ent / cos(theta)."""
        from dem_terrains.release import ERODIBLE_DEPTH, rasterize_polygons

        p = self.params
        if p.path is not None:
            depth = rasterize_polygons(terrain, p.path, ERODIBLE_DEPTH, p.attribute, p.thickness_m)
        elif p.thickness_m is not None:
            depth = np.where(terrain.nodata_mask, 0.0, p.thickness_m)
        elif ERODIBLE_DEPTH in terrain.grid.at_node:
            depth = terrain.grid.at_node[ERODIBLE_DEPTH]
        else:
            raise InputError("effects.entrainment: give path (ENT polygons) or thickness_m, or put the field "
                             f"{ERODIBLE_DEPTH!r} on the grid")
        return np.asarray(depth, float) * p.density_kg_per_m3


@EFFECTS.register("resistance", Table({
    "path": FilePath("resistance (forest) polygons (AvaFrame Inputs/RES/*.shp or GeoJSON)",
                     suffixes=(".shp", ".geojson", ".json")),
    "c_res_per_m": Number("drag coefficient c_res of tau_res = rho c_res h |U|^2 (1/m)", minimum=0.0,
                          default=0.01),
}), "forest drag rho c_res h |U|^2 inside the RES polygons (AvaFrame cResH)")
class Resistance(FlowEffect):
    def pack(self, params, context):
        params[K.P_RES] = 1.0

    def coefficient(self, terrain) -> np.ndarray:
        """c_res at nodes (1/m): inside the polygons, else 0."""
        from dem_terrains.release import rasterize_polygons

        field = "avalanche__resistance_coefficient"
        had = field in terrain.grid.at_node
        values = rasterize_polygons(terrain, self.params.path, field, value=self.params.c_res_per_m).copy()
        if not had:
            terrain.grid.delete_field("node", field)
        return values


def check_one_friction_law(effects, path: str = "effects") -> None:
    """Raise unless exactly one friction law is listed."""
    given = [name for name in FRICTION_LAWS if name in effects]
    if len(given) != 1:
        raise InputError(f"{path}: give exactly one friction law of {', '.join(FRICTION_LAWS)} "
                         f"(got {', '.join(given) if given else 'none'})")
