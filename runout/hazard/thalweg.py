"""Moved to :mod:`runout.analysis.thalweg` (the analysis layer below the models); kept for importers."""

from runout.analysis.thalweg import Thalweg

__all__ = ["Thalweg"]
