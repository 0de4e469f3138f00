"""Effect registry, model registry, scene loading, overrides and the TOML echo."""

import tomllib

import pytest

from runout.effects import EffectRegistry
from runout.errors import InputError
from runout.scene.catalog import embedded_scenes
from runout.scene.load import load_scene, validate
from runout.scene.overrides import parse_overrides
from runout.scene.toml_write import dumps
from runout.schema import Context, Number, Table


def make_registry(name):
    reg = EffectRegistry(name)

    @reg.register("friction", Table({"mu": Number("Coulomb coefficient", minimum=0)}), "friction")
    class Friction:
        def __init__(self, params):
            self.mu = params.mu

    @reg.register("drag", Table({"c_per_m": Number("c", minimum=0, default=0.01)}), "drag",
                  requires=("friction",))
    class Drag:
        def __init__(self, params):
            self.c = params.c_per_m

    return reg, Friction, Drag


REG, FRICTION, _ = make_registry("test-model")


def test_only_listed_effects_are_built_in_registry_order():
    spec = REG.table_spec()
    ctx = Context("s.toml")
    effects = spec.check({"drag": {}, "friction": {"mu": 0.2}}, "effects", ctx)
    assert tuple(effects) == ("friction", "drag")
    built = REG.build(effects)
    assert isinstance(built["friction"], FRICTION) and built["friction"].mu == 0.2
    assert built["drag"].c == 0.01
    assert REG.build(spec.check({"friction": {"mu": 0.1}}, "effects", ctx)).keys() == {"friction"}
    assert REG.build(spec.absent("effects", ctx)) == {}


@pytest.mark.parametrize("effects, fragments", [
    ({"frction": {"mu": 1}}, ["'effects.frction'", "unknown effect", "known: friction, drag"]),
    ({"friction": 3}, ["'effects.friction'", "is a table"]),
    ({"friction": {"mu": -1}}, ["'effects.friction.mu'", ">= 0"]),
    ({"friction": {"mu": 0.1, "nu": 1}}, ["'effects.friction.nu'", "unknown key"]),
    ({"drag": {}}, ["'effects.drag'", "needs effect 'friction'"]),
])
def test_bad_effects_are_one_line_errors(effects, fragments):
    with pytest.raises(InputError) as info:
        REG.table_spec().check(effects, "effects", Context("s.toml"))
    for fragment in fragments:
        assert fragment in str(info.value)


def test_registries_refuse_duplicates():
    with pytest.raises(ValueError):
        EffectRegistry("test-model")
    with pytest.raises(ValueError):
        REG.register("friction", Table({}), "again")(object)


def test_unknown_model_lists_the_known_ones():
    with pytest.raises(InputError, match="key 'model': 'avalanche'.*'pointmass'"):
        validate({"model": "avalanche"}, source="x.toml")
    with pytest.raises(InputError, match="key 'model': missing"):
        validate({}, source="x.toml")


def test_embedded_scenes_load_and_validate():
    scenes = embedded_scenes()
    assert "valley_terrain" in scenes
    for name in scenes:
        scene = load_scene(name)
        assert scene.source == f"embedded:{name}" and scene.name == name
        assert len(scene.digest()) == 12


def test_scene_file_errors_name_the_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('model = "terrain"\n[terrain]\nkind = "parabolic_valley"\nslope_deg = 95\n')
    with pytest.raises(InputError) as info:
        load_scene(bad)
    assert str(bad) in str(info.value) and "'terrain.slope_deg'" in str(info.value)
    broken = tmp_path / "broken.toml"
    broken.write_text("model = \n")
    with pytest.raises(InputError, match="invalid TOML"):
        load_scene(broken)
    with pytest.raises(InputError, match="scene file not found"):
        load_scene(tmp_path / "missing.toml")
    with pytest.raises(InputError, match="no such scene file or embedded scene"):
        load_scene("no_such_scene")


def test_overrides_revalidate_and_change_the_hash():
    scene = load_scene("valley_terrain")
    changed = scene.with_values({"terrain.slope_deg": 35})
    assert changed.terrain.slope_deg == 35.0 and scene.terrain.slope_deg == 30.0
    assert changed.digest() != scene.digest()
    with pytest.raises(InputError, match="'terrain.slope_deg'"):
        scene.with_values({"terrain.slope_deg": 120})
    assert parse_overrides(["a.b=1", "c='x'", "d=[1, 2]", "e=word"]) == {
        "a.b": 1, "c": "x", "d": [1, 2], "e": "word"}
    with pytest.raises(InputError, match="KEY=VALUE"):
        parse_overrides(["novalue"])


def test_toml_echo_round_trips():
    scene = load_scene("valley_terrain")
    assert tomllib.loads(scene.to_toml()) == scene.to_dict()
    data = {"a": 1, "b": 2.5, "c": "q\"uote", "d": [1.0, 2.0], "t": {"x": True, "u": {"y": 1e-9}}}
    assert tomllib.loads(dumps(data)) == data
