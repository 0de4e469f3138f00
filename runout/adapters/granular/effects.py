"""The effects of the granular model: each one a law slot (or the body force) and its pair constants.

A scene lists ``[effects.NAME]``; :data:`EFFECTS` validates the parameters and builds only the listed
effects. Every effect is one class here that follows :class:`GranularEffect` and declares everything
about itself: its name, slot, schema and requirements (registration, by :func:`effect`); its parameter
packing (``fill``: its columns of the pair table of :mod:`mps.granular.materials`, from its global
parameters and its optional per-pair overrides ``[effects.NAME.pairs."a-b"]``, ``a`` and ``b`` material
names or ``wall``); what it contributes (``law``: the law its slot binds in the compiled contact kernel,
:data:`mps.granular.specialised.LAWS`); the solver state it sets (``sets``, ``state``); and its scene
checks (``check_scene``). Adding an effect is adding a class (and its tests); a new law also needs its
kernel in :mod:`mps.granular.laws` and its combinations in :mod:`mps.granular.specialised`.

====================  ===========  ============  ================================================
effect                slot         law           pair constants / state
====================  ===========  ============  ================================================
contact               normal       linear/hertz  damping ratio; stiffness (linear) or E* (Hertz)
sliding_friction      tangential   coulomb       mu, k_t/k_n, gamma_t/gamma_n
rolling_resistance    rolling      jiang         beta, zeta, rolling stiffness and yield factors
twisting_resistance   twisting     spring        mu_twist, twisting stiffness factor
gravity               body_force   --            sets ``gravity`` (the acceleration)
====================  ===========  ============  ================================================
"""

from __future__ import annotations

from typing import Any, ClassVar

from mps.granular import materials as M
from mps.granular.solver import BODY_FORCE
from mps.granular.specialised import LAWS
from runout.effects import EffectRegistry
from runout.schema import MISSING, Context, Number, Section, Spec, String, Table, _show

EFFECTS = EffectRegistry("granular")

#: the slot of the normal contact law: without an effect there, there are no contacts at all
NORMAL = "normal"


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


class GranularEffect:
    """The protocol of a granular effect (the base class of every effect here).

    Attributes
    ----------
    name, slot, doc : str
        Scene key ``[effects.NAME]``, the slot it fills (a law slot of
        :data:`~mps.granular.specialised.LAWS` or ``body_force``; one effect per slot) and one line for
        the scene reference.
    schema : Table
    requires : tuple of str
        Effects that must be listed too.
    law : str or None
        The law its slot binds (contact effects).
    sets : tuple of str
        The solver state it sets (keys of :meth:`state`).
    """

    name: ClassVar[str]
    slot: ClassVar[str]
    doc: ClassVar[str]
    schema: ClassVar[Table]
    requires: ClassVar[tuple[str, ...]] = ()
    sets: ClassVar[tuple[str, ...]] = ()
    law: str | None = None

    def __init__(self, params: Section):
        self.params = params

    def fill(self, table: M.PairTable, dimension: int) -> None:
        """Write its constants into the pair table (nothing by default)."""

    def state(self) -> dict[str, Any]:
        """The solver state it sets, ``{key: value}`` for the keys of :attr:`sets`."""
        return {}

    @classmethod
    def check_scene(cls, scene: Section, ctx: Context) -> None:
        """Checks across sections for a scene that lists this effect (one-line errors)."""


def effect(cls: type[GranularEffect]) -> type[GranularEffect]:
    """Register an effect class by its declarations."""
    return EFFECTS.register(cls.name, cls.schema, cls.doc, requires=cls.requires, slot=cls.slot)(cls)


class PairEffect(GranularEffect):
    """Base of the contact effects: resolves a parameter for a pair (override, else global)."""

    def __init__(self, params: Section):
        super().__init__(params)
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


@effect
class Contact(PairEffect):
    r"""Normal contact: linear spring–dashpot (contact time or stiffness) or Hertz, clipped to no attraction."""

    name, slot, schema = "contact", NORMAL, CONTACT_SCHEMA
    doc = "normal spring-dashpot contact between particles and with walls"

    def __init__(self, params: Section):
        super().__init__(params)
        self.law = params.law

    def stiffness_input(self, a: str, b: str) -> str:
        """The parameter that sets the normal stiffness of the pair ``a-b`` (the Hertz modulus, or the
        linear law's stiffness or contact time: a pair override of either wins over the global one)."""
        if self.law == "hertz":
            return "effective_modulus_Pa"
        if self.pair_has("stiffness_N_per_m", a, b) or (
                not self.pair_has("contact_time_s", a, b) and self.params.stiffness_N_per_m is not None):
            return "stiffness_N_per_m"
        return "contact_time_s"

    def stiffness_key(self, a: str, b: str) -> tuple[str, str, float]:
        """Scene key, parameter name and value of the input that sets the normal stiffness of ``a-b``."""
        name = self.stiffness_input(a, b)
        where = f"effects.{self.name}.pairs.{a}-{b}" if self.pair_has(name, a, b) else f"effects.{self.name}"
        return f"{where}.{name}", name, float(self.value(name, a, b))

    def fill(self, table: M.PairTable, dimension: int) -> None:
        for a, b in table.pairs():
            na, nb = table.names[a], table.names[b]
            e = self.value("restitution", na, nb)
            table.set(a, b, M.DAMPING_RATIO, M.damping_ratio(e))
            if self.law == "hertz":
                table.set(a, b, M.HERTZ_COEF, 4.0 / 3.0 * self.value("effective_modulus_Pa", na, nb))
                continue
            if self.stiffness_input(na, nb) == "stiffness_N_per_m":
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


@effect
class SlidingFriction(PairEffect):
    """Tangential spring :math:`F_t = -k_t\\xi - \\gamma_t v_t`, :math:`|F_t| \\le \\mu F_n`."""

    name, slot, schema = "sliding_friction", "tangential", SLIDING_SCHEMA
    doc = "tangential history spring with a Coulomb limit"
    requires = ("contact",)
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


@effect
class RollingResistance(PairEffect):
    """Rolling spring with stiffness, damping and yield moment from β and ζ (or μ_r)."""

    name, slot, schema = "rolling_resistance", "rolling", ROLLING_SCHEMA
    doc = "elastic-plastic rolling resistance (Jiang et al. 2005, 2015): shape parameter and critical angle"
    requires = ("sliding_friction",)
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


@effect
class TwistingResistance(PairEffect):
    """Twisting spring with Coulomb-like yield."""

    name, slot, schema = "twisting_resistance", "twisting", TWISTING_SCHEMA
    doc = "elastic-plastic twisting spring about the contact normal (3-D)"
    requires = ("sliding_friction",)
    law = "spring"

    @classmethod
    def check_scene(cls, scene: Section, ctx: Context) -> None:
        if scene.numerics.dimension == 2:
            raise ctx.error(f"effects.{cls.name}", "twisting needs dimension = 3")

    def fill(self, table: M.PairTable, dimension: int) -> None:
        for a, b in table.pairs():
            na, nb = table.names[a], table.names[b]
            table.set(a, b, M.MU_TWIST, self.value("mu_twist", na, nb))
            table.set(a, b, M.TWIST_K, self.value("stiffness_factor", na, nb))


# -- gravity ---------------------------------------------------------------------------------------
GRAVITY_SCHEMA = Table({
    "acceleration_m_per_s2": Number("magnitude of the gravitational acceleration (m/s^2)", minimum=0, default=9.81),
}, "gravity; its direction comes from the case (the slope frame)")


@effect
class Gravity(GranularEffect):
    """Body force m g; its direction comes from the case (the slope frame)."""

    name, slot, schema = "gravity", BODY_FORCE, GRAVITY_SCHEMA
    doc = "gravity (direction from the case geometry)"
    sets = ("gravity",)

    def __init__(self, params: Section):
        super().__init__(params)
        self.acceleration = float(params.acceleration_m_per_s2)

    def state(self) -> dict[str, Any]:
        return {"gravity": self.acceleration}


def law_names(effects: dict) -> dict | None:
    """Law per slot of :data:`~mps.granular.specialised.LAWS` for the built effects (``"none"`` where no
    effect fills the slot), or None when nothing fills the normal slot (no contacts)."""
    filled = {e.slot: e.law for e in effects.values() if e.slot in LAWS}
    if NORMAL not in filled:
        return None
    return {slot: filled.get(slot, "none") for slot in LAWS}


def fill_table(effects: dict, table: M.PairTable, dimension: int) -> M.PairTable:
    """The pair table with the constants of the built effects."""
    for e in effects.values():
        e.fill(table, dimension)
    return table


def modes(effects: dict) -> tuple[str, ...]:
    """Contact modes present besides normal (for the time step): the filled law slots."""
    filled = {e.slot for e in effects.values()}
    return tuple(slot for slot in LAWS if slot != NORMAL and slot in filled)


def effect_slots(effects: dict) -> dict[str, str]:
    """Slot -> name of the built effect that fills it (the solver's stage counters)."""
    return {e.slot: name for name, e in effects.items()}


def solver_state(effects: dict) -> dict[str, Any]:
    """The solver state the built effects set (``gravity``: the acceleration, m/s^2)."""
    out: dict[str, Any] = {}
    for e in effects.values():
        out.update(e.state())
    return out
