"""The version of the package (one place; ``runout.__version__`` re-exports it)."""

__version__ = "0.1.0"
