"""Embedded scenes of the granular model (``runout simulate surface_avalanche`` ...)."""
