"""Depth-averaged (shallow) avalanche flow on the Landlab raster: model ``flow`` (docs/flow.md)."""
