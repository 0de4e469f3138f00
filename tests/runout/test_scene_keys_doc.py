"""The scene-key reference docs/scene-keys.md is the generator's output, and the generator covers every key."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

from runout.cli.main import main
from runout.models import get_model, model_modules
from runout.scene import keys_doc
from runout.scene.schema import Boolean, Integer, Number, OneOf, String, Table

REPO = Path(__file__).resolve().parents[2]


def test_committed_reference_equals_the_generated_one():
    committed = (REPO / keys_doc.DOC_PATH).read_text(encoding="utf-8")
    assert committed == keys_doc.render(), (
        f"{keys_doc.DOC_PATH} is out of date with the scene schema: regenerate it with `{keys_doc.COMMAND}`")


def _key_paths(spec, path=""):
    """Every key path a schema declares, walked independently of the renderer."""
    if isinstance(spec, Table):
        for key, sub in spec.fields.items():
            yield from _key_paths(sub, f"{path}.{key}" if path else key)
    elif isinstance(spec, OneOf):
        yield f"{path}.{spec.discriminator}"
        for table in spec.variants.values():
            yield from _key_paths(table, path)
    else:
        yield path


def test_every_model_key_and_effect_has_a_row():
    text = keys_doc.render()
    assert tuple(model_modules()), "the model registry is empty"
    for name in tuple(model_modules()):
        model = get_model(name)
        section = text.split(f"## Model `{name}`\n", 1)[1].split("\n## Model `", 1)[0]
        for path in _key_paths(model.schema):
            assert f"| `{path}`" in section, f"model {name}: no row for key {path}"
        if model.effects.model == name:
            for effect in model.effects.names():
                assert f"#### `[effects.{effect}]`" in section, f"model {name}: effect {effect} missing"
                for path in _key_paths(model.effects.spec(effect).schema, f"effects.{effect}"):
                    assert f"| `{path}`" in section, f"model {name}: no row for {path}"


class _Registry:
    """The part of an effect registry the generator reads."""

    model = "demo"

    def __init__(self, effects):
        self._effects = effects

    def names(self):
        return tuple(self._effects)

    def spec(self, name):
        return self._effects[name]


def test_a_small_schema_renders_type_default_bounds_choices_and_doc():
    ground = OneOf({"plane": Table({"slope_deg": Number("slope angle (degrees)", minimum=0, exclusive_maximum=90,
                                                        default=30.0)}, "an inclined plane"),
                    "flat": Table({}, "level ground")}, "the ground", default_kind="plane")
    schema = Table({
        "model": String("which model", choices=("demo",)),
        "ground": ground,
        "numerics": Table({"steps": Integer("number of steps", minimum=1),
                           "scheme": String("time scheme | order", choices=("rk4", "euler"), default="rk4"),
                           "log": Boolean("write a log", optional=True)}, "numbers"),
    })
    drag = SimpleNamespace(name="drag", doc="a drag force", requires=("friction",),
                           schema=Table({"c_per_m": Number("coefficient (1/m)", exclusive_minimum=0)}))
    spin = SimpleNamespace(name="spin", doc="a spin", requires=(), schema=Table({}))
    model = SimpleNamespace(name="demo", doc="A demo model.", schema=schema,
                            effects=_Registry({"drag": drag, "spin": spin}))
    text = keys_doc.model_section(model)
    assert "| `model` | string | required | one of `demo` | which model |" in text
    assert ("| `ground.kind` | string | \"plane\" | one of `plane`, `flat` | the ground (`plane`: an inclined plane; "
            "`flat`: level ground) |") in text
    assert ("| `ground.slope_deg` (ground.kind = `plane`) | number | 30.0 | >= 0, < 90 | slope angle (degrees) |"
            in text)
    assert "| `numerics.steps` | integer | required | >= 1 | number of steps |" in text
    assert "| `numerics.scheme` | string | \"rk4\" | one of `rk4`, `euler` | time scheme \\| order |" in text
    assert "| `numerics.log` | boolean | optional |  | write a log |" in text
    assert "| `numerics` | table | required |  | numbers |" in text           # its `steps` has no default
    assert "Needs `[effects.friction]` too." in text
    assert "| `effects.drag.c_per_m` | number | required | > 0 | coefficient (1/m) |" in text
    assert "No keys: an empty table switches it on." in text


def test_cli_prints_one_model_and_writes_the_reference(tmp_path, capsys):
    assert main(["scenes", "keys", "pointmass"]) == 0
    out = capsys.readouterr().out
    assert "## Model `pointmass`" in out and "## Model `mps`" not in out
    target = tmp_path / "keys.md"
    assert main(["scenes", "keys", "--write", str(target)]) == 0
    assert target.read_text(encoding="utf-8") == keys_doc.render()


def test_cli_names_the_known_models_for_an_unknown_one(capsys):
    assert main(["scenes", "keys", "nope"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "'nope'" in err and "'pointmass'" in err
