"""The scene schema language, re-exported from :mod:`runout.schema` (it lives below the registries,
which use it; this path keeps working for scene code)."""

from runout.schema import (  # noqa: F401
    MISSING, Context, _show, _type_name, Spec, Number, Integer, Boolean,
    String, FilePath, Array, Section, _plain, _join, Table, OneOf,
)
