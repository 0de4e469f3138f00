"""Atomic file output, re-exported from :mod:`dem_terrains.atomic` (the base layer defines it)."""

from dem_terrains.atomic import atomic_path, write_bytes, write_text

__all__ = ["atomic_path", "write_bytes", "write_text"]
