"""Scenes: the strict TOML schema (:mod:`~runout.schema`), shared sections (:mod:`~runout.scene.common`,
:mod:`~runout.scene.terrain`), loading and validation (:mod:`~runout.scene.load`), overrides and the
embedded-scene catalog (:mod:`~runout.scene.catalog`)."""
