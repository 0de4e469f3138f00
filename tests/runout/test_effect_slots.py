"""Effects declare the slots they fill; a second effect on a taken slot is refused at registration, and
an effect's scene checks run on every scene that lists it."""

import pytest

from runout.adapters.granular.effects import EFFECTS as GRANULAR
from runout.adapters.mps.effects import EFFECTS as MPS
from runout.effects import EffectRegistry
from runout.errors import InputError
from runout.scene.common import scene_schema
from runout.schema import Context, Number, Table

MU = Table({"mu": Number("Coulomb coefficient", minimum=0)})


def test_two_effects_on_one_slot_are_refused_at_registration():
    reg = EffectRegistry("slot-test")
    reg.register("coulomb", MU, "Coulomb friction", slot="basal_resistance")(object)
    with pytest.raises(ValueError) as err:
        reg.register("voellmy", MU, "Voellmy friction", slot="basal_resistance")(object)
    message = str(err.value)
    assert "\n" not in message
    assert "'voellmy'" in message and "'coulomb'" in message and "'basal_resistance'" in message
    assert reg.names() == ("coulomb",)  # the refused effect is not registered
    assert reg.slots() == {"basal_resistance": "coulomb"}


def test_an_effect_with_several_slots_and_the_default_slot():
    reg = EffectRegistry("slot-test-2")
    reg.register("spreading", MU, "lateral spreading", slot=("branching", "mass_share"))(object)
    reg.register("curvature", MU, "centripetal term")(object)  # fills a slot of its own name
    assert reg.slots() == {"branching": "spreading", "mass_share": "spreading", "curvature": "curvature"}
    with pytest.raises(ValueError, match="fills slot 'mass_share', which effect 'spreading'"):
        reg.register("deposition", MU, "deposition", slot="mass_share")(object)


def test_the_models_fill_each_slot_once():
    assert MPS.slots() == {"body_force": "gravity", "incompressibility": "pressure",
                           "viscous_stress": "viscosity", "rheology": "bingham", "bed_slip": "wall_slip",
                           "collision": "collision"}
    assert GRANULAR.slots() == {"normal": "contact", "tangential": "sliding_friction",
                                "rolling": "rolling_resistance", "twisting": "twisting_resistance",
                                "body_force": "gravity"}


def test_scene_checks_of_listed_effects_run_on_the_scene():
    reg = EffectRegistry("slot-test-3")

    @reg.register("needs_two", MU, "an effect that needs two of something")
    class NeedsTwo:
        @classmethod
        def check_scene(cls, scene, ctx):
            if scene.count.n < 2:
                raise ctx.error("count.n", "needs_two needs n >= 2")

    schema = scene_schema("slot-test-3", reg, {"count": Table({"n": Number("how many", default=1)})})
    base = {"model": "slot-test-3", "count": {"n": 1}}
    schema.check(base, "", Context("s.toml"))  # not listed: not checked
    with pytest.raises(InputError, match=r"^s.toml: key 'count.n': needs_two needs n >= 2$"):
        schema.check({**base, "effects": {"needs_two": {"mu": 0.1}}}, "", Context("s.toml"))
