"""The effects of the granular model: each one a law slot (or a body force) and its pair constants.

A scene lists ``[effects.NAME]``; :data:`EFFECTS` validates the parameters and builds only the listed
effects. Every contact effect fills its columns of the pair table (:mod:`mps.granular.materials`) from
its global parameters and its optional per-pair overrides ``[effects.NAME.pairs."a-b"]`` (``a`` and
``b`` are material names or ``wall``) and names the law its slot takes.
"""

from __future__ import annotations

from mps.granular import materials as M
from runout.effects import EffectRegistry
from runout.schema import MISSING, Context, Number, Section, Spec, String, Table, _show

EFFECTS = EffectRegistry("granular")


class NamedTables(Spec):
    """A table of named sub-tables that all follow ``item`` (``[materials.NAME]``, ``[pairs."a-b"]``).

    Parameters
    ----------
    item : Table
    key_doc : str
        What a key is, for messages.
    min_items : int
    """

    kind = "table"

    def __init__(self, item: Table, doc: str = "", *, key_doc: str = "a name", min_items: int = 0, **kw):
        super().__init__(doc, **kw)
        self.item = item
        self.key_doc = key_doc
        self.min_items = min_items

    def describe(self) -> str:
        return f"a table of [NAME] tables ({self.key_doc})"

    def absent(self, path: str, ctx: Context):
        if self.default is not MISSING or self.min_items == 0:
            return Section({}, path)
        return super().absent(path, ctx)

    def check(self, value, path: str, ctx: Context) -> Section:
        if not hasattr(value, "items") or isinstance(value, str):
            raise self.fail(value, path, ctx)
        if len(value) < self.min_items:
            raise ctx.error(path, f"needs at least {self.min_items} entry ({self.key_doc})")
        out = {}
        for key, item in value.items():
            sub = f"{path}.{key}"
            if not hasattr(item, "items"):
                raise ctx.error(sub, f"{_show(item)}: expected a table [{sub}]")
            out[key] = self.item.check(item, sub, ctx)
        return Section(out, path)


def split_pair(name: str) -> tuple[str, str] | None:
    """``"a-b" -> ("a", "b")`` or None when the name is not of that form."""
    parts = name.split("-")
    if len(parts) != 2 or not all(parts):
        return None
    return parts[0], parts[1]


def pair_overrides(fields: dict) -> NamedTables:
    """Per-pair overrides of some of an effect's parameters (all optional)."""
    table = Table({k: _optional(v) for k, v in fields.items()}, "values for this pair of materials")
    return NamedTables(table, "per material pair values, [<effect>.pairs.\"a-b\"]",
                       key_doc="'a-b' with material names or 'wall'")


def _optional(spec: Spec) -> Spec:
    clone = type(spec).__new__(type(spec))
    clone.__dict__.update(spec.__dict__)
    clone.default = MISSING
    clone.optional = True
    return clone


class PairEffect:
    """Base of the contact effects: resolves a parameter for a pair (override, else global)."""

    slot = ""
    law = ""

    def __init__(self, params: Section):
        self.params = params
        self._pairs = {}
        for name, values in params.get("pairs", {}).items():
            a, b = split_pair(name)
            self._pairs[frozenset((a, b))] = values

    def value(self, key: str, a: str, b: str):
        override = self._pairs.get(frozenset((a, b)))
        if override is not None and override[key] is not None:
            return override[key]
        return self.params[key]

    def pair_has(self, key: str, a: str, b: str) -> bool:
        override = self._pairs.get(frozenset((a, b)))
        return override is not None and override[key] is not None

    def fill(self, table: M.PairTable, dimension: int) -> None:  # pragma: no cover - abstract
        raise NotImplementedError


# -- contact ---------------------------------------------------------------------------------------
_CONTACT_FIELDS = {
    "contact_time_s": Number("contact time of the linear spring-dashpot, the damped half period (s)",
                             exclusive_minimum=0, optional=True),
    "stiffness_N_per_m": Number("normal stiffness of the linear spring (N/m)", exclusive_minimum=0,
                                optional=True),
    "effective_modulus_Pa": Number("effective Young's modulus E* of the Hertz law (Pa)",
                                   exclusive_minimum=0, optional=True),
    "restitution": Number("restitution target e of the dashpot (-)", exclusive_minimum=0, maximum=1,
                          default=0.5),
}


def _contact_check(section: Section, path: str, ctx: Context) -> None:
    def check(values, where, partial):
        given = [k for k in ("contact_time_s", "stiffness_N_per_m", "effective_modulus_Pa")
                 if values[k] is not None]
        if section.law == "linear":
            if "effective_modulus_Pa" in given:
                raise ctx.error(f"{where}.effective_modulus_Pa", "only for law = 'hertz'")
            if len(given) > 1:
                raise ctx.error(where, "give contact_time_s or stiffness_N_per_m, not both")
            if not given and not partial:
                raise ctx.error(where, "the linear law needs contact_time_s or stiffness_N_per_m")
        else:
            wrong = [k for k in given if k != "effective_modulus_Pa"]
            if wrong:
                raise ctx.error(f"{where}.{wrong[0]}", "not used by law = 'hertz' (give effective_modulus_Pa)")
            if not given and not partial:
                raise ctx.error(where, "the hertz law needs effective_modulus_Pa")

    check(section, path, False)
    for name, values in section.pairs.items():
        check(values, f"{path}.pairs.{name}", True)


CONTACT_SCHEMA = Table({
    "law": String("normal force law", choices=("linear", "hertz"), default="linear"),
    **_CONTACT_FIELDS,
    "pairs": pair_overrides(_CONTACT_FIELDS),
}, "normal contact force", checks=(_contact_check,))


@EFFECTS.register("contact", CONTACT_SCHEMA, "normal spring-dashpot contact between particles and with walls")
class Contact(PairEffect):
    r"""Normal contact: linear spring–dashpot (contact time or stiffness) or Hertz, clipped to no attraction."""

    slot = "normal"

    def __init__(self, params: Section):
        super().__init__(params)
        self.law = params.law

    def fill(self, table: M.PairTable, dimension: int) -> None:
        for a, b in table.pairs():
            na, nb = table.names[a], table.names[b]
            e = self.value("restitution", na, nb)
            table.set(a, b, M.DAMPING_RATIO, M.damping_ratio(e))
            if self.law == "hertz":
                table.set(a, b, M.HERTZ_COEF, 4.0 / 3.0 * self.value("effective_modulus_Pa", na, nb))
                continue
            # a pair override of either stiffness input wins over the global one
            if self.pair_has("stiffness_N_per_m", na, nb) or (
                    not self.pair_has("contact_time_s", na, nb) and self.params.stiffness_N_per_m is not None):
                table.set(a, b, M.KN_CONST, self.value("stiffness_N_per_m", na, nb))
                table.set(a, b, M.KN_PER_MASS, 0.0)
            else:
                table.set(a, b, M.KN_CONST, 0.0)
                table.set(a, b, M.KN_PER_MASS, M.stiffness_per_mass(self.value("contact_time_s", na, nb), e))


# -- sliding friction ------------------------------------------------------------------------------
_SLIDING_FIELDS = {
    "mu": Number("Coulomb sliding friction coefficient (-)", minimum=0, default=0.5),
    "stiffness_ratio": Number("tangential to normal stiffness k_t/k_n (-)", exclusive_minimum=0, default=2.0 / 7.0),
    "damping_ratio": Number("tangential to normal damping gamma_t/gamma_n (-)", minimum=0, default=2.0 / 7.0),
}
SLIDING_SCHEMA = Table({**_SLIDING_FIELDS, "pairs": pair_overrides(_SLIDING_FIELDS)},
                       "tangential history spring with a Coulomb limit")


@EFFECTS.register("sliding_friction", SLIDING_SCHEMA, "tangential history spring with a Coulomb limit",
                  requires=("contact",))
class SlidingFriction(PairEffect):
    """Tangential spring :math:`F_t = -k_t\\xi - \\gamma_t v_t`, :math:`|F_t| \\le \\mu F_n`."""

    slot = "tangential"
    law = "coulomb"

    def fill(self, table: M.PairTable, dimension: int) -> None:
        for a, b in table.pairs():
            na, nb = table.names[a], table.names[b]
            table.set(a, b, M.MU, self.value("mu", na, nb))
            table.set(a, b, M.KT_RATIO, self.value("stiffness_ratio", na, nb))
            table.set(a, b, M.GT_RATIO, self.value("damping_ratio", na, nb))


# -- rolling resistance ----------------------------------------------------------------------------
_ROLLING_FIELDS = {
    "shape_beta": Number("shape parameter beta: contact width / effective diameter (-)", exclusive_minimum=0,
                         default=1.0),
    "critical_angle_zeta": Number("critical relative angle coefficient zeta (-)", exclusive_minimum=0,
                                  optional=True),
    "mu_r": Number("rolling friction coefficient mu_r = zeta beta / 3 (2-D) or / 2 (3-D); instead of zeta",
                   exclusive_minimum=0, optional=True),
}


def _rolling_check(section: Section, path: str, ctx: Context) -> None:
    def both(values, where):
        if values["critical_angle_zeta"] is not None and values["mu_r"] is not None:
            raise ctx.error(where, "give critical_angle_zeta or mu_r, not both")

    both(section, path)
    if section.critical_angle_zeta is None and section.mu_r is None:
        raise ctx.error(path, "rolling resistance needs critical_angle_zeta or mu_r")
    for name, values in section.pairs.items():
        both(values, f"{path}.pairs.{name}")


ROLLING_SCHEMA = Table({**_ROLLING_FIELDS, "pairs": pair_overrides(_ROLLING_FIELDS)},
                       "rolling resistance after Jiang et al.", checks=(_rolling_check,))


@EFFECTS.register("rolling_resistance", ROLLING_SCHEMA,
                  "elastic-plastic rolling resistance (Jiang et al. 2005, 2015): shape parameter and critical angle",
                  requires=("sliding_friction",))
class RollingResistance(PairEffect):
    """Rolling spring with stiffness, damping and yield moment from β and ζ (or μ_r)."""

    slot = "rolling"
    law = "jiang"

    def zeta(self, a: str, b: str, dimension: int) -> float:
        """ζ of a pair: the most specific of ζ and μ_r given (μ_r kept fixed when β changes)."""
        beta = self.value("shape_beta", a, b)
        factor = M.rolling_friction_factor(dimension)
        for source in ("pair", "global"):
            values = self._pairs.get(frozenset((a, b))) if source == "pair" else self.params
            if values is None:
                continue
            if values["critical_angle_zeta"] is not None:
                return float(values["critical_angle_zeta"])
            if values["mu_r"] is not None:
                return float(values["mu_r"]) / (factor * beta)
        raise AssertionError("validated scenes give zeta or mu_r")

    def mu_r(self, a: str, b: str, dimension: int) -> float:
        """Equivalent rolling friction ζβ/3 (2-D) or ζβ/2 (3-D)."""
        return M.rolling_friction_factor(dimension) * self.zeta(a, b, dimension) * self.value("shape_beta", a, b)

    def fill(self, table: M.PairTable, dimension: int) -> None:
        fk, fy = M.ROLLING_FACTORS[dimension]
        for a, b in table.pairs():
            na, nb = table.names[a], table.names[b]
            table.set(a, b, M.BETA, self.value("shape_beta", na, nb))
            table.set(a, b, M.ZETA, self.zeta(na, nb, dimension))
            table.set(a, b, M.ROLL_K, fk)
            table.set(a, b, M.ROLL_Y, fy)


# -- twisting resistance ---------------------------------------------------------------------------
_TWISTING_FIELDS = {
    "mu_twist": Number("twisting yield coefficient: M_tw <= mu_twist F_n rbar (-)", minimum=0, default=0.1),
    "stiffness_factor": Number("k_tw = stiffness_factor k_t rbar^2 (-)", exclusive_minimum=0, default=0.5),
}
TWISTING_SCHEMA = Table({**_TWISTING_FIELDS, "pairs": pair_overrides(_TWISTING_FIELDS)},
                        "elastic-plastic twisting resistance (3-D only)")


@EFFECTS.register("twisting_resistance", TWISTING_SCHEMA,
                  "elastic-plastic twisting spring about the contact normal (3-D)",
                  requires=("sliding_friction",))
class TwistingResistance(PairEffect):
    """Twisting spring with Coulomb-like yield."""

    slot = "twisting"
    law = "spring"

    def fill(self, table: M.PairTable, dimension: int) -> None:
        for a, b in table.pairs():
            na, nb = table.names[a], table.names[b]
            table.set(a, b, M.MU_TWIST, self.value("mu_twist", na, nb))
            table.set(a, b, M.TWIST_K, self.value("stiffness_factor", na, nb))


# -- gravity ---------------------------------------------------------------------------------------
GRAVITY_SCHEMA = Table({
    "acceleration_m_per_s2": Number("magnitude of the gravitational acceleration (m/s^2)", minimum=0, default=9.81),
}, "gravity; its direction comes from the case (the slope frame)")


@EFFECTS.register("gravity", GRAVITY_SCHEMA, "gravity (direction from the case geometry)")
class Gravity:
    """Body force m g."""

    def __init__(self, params: Section):
        self.acceleration = float(params.acceleration_m_per_s2)


def law_names(effects: dict) -> dict | None:
    """Law per slot for the built effects, or None when there is no contact."""
    if "contact" not in effects:
        return None
    laws = {"normal": effects["contact"].law, "tangential": "none", "rolling": "none", "twisting": "none"}
    for effect in effects.values():
        if isinstance(effect, PairEffect) and effect.slot != "normal":
            laws[effect.slot] = effect.law
    return laws


def fill_table(effects: dict, table: M.PairTable, dimension: int) -> M.PairTable:
    for effect in effects.values():
        if isinstance(effect, PairEffect):
            effect.fill(table, dimension)
    return table


def modes(effects: dict) -> tuple[str, ...]:
    """Contact modes present besides normal (for the time step)."""
    return tuple(m for m, e in (("tangential", "sliding_friction"), ("rolling", "rolling_resistance"),
                                ("twisting", "twisting_resistance")) if e in effects)

