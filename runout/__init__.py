"""runout: verified, fast snow-avalanche simulation on gridded terrain.

The point-mass Python API is available lazily from the top level (``import runout`` stays light: no
numpy is imported until one of these names is used): :func:`load_dem`, :func:`load_release`,
:func:`pointmass_scene`, :func:`run_path`, :func:`run_ensemble` (see :mod:`runout.pointmass.api`).
"""
from runout.version import __version__ as __version__

_POINTMASS_API = ("load_dem", "load_release", "pointmass_scene", "run_path", "run_ensemble")


def __getattr__(name):
    if name in _POINTMASS_API:
        # lazy for start-up speed: ``import runout`` loads no numpy (see the module docstring)
        from runout.pointmass import api

        return getattr(api, name)
    raise AttributeError(f"module 'runout' has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + list(_POINTMASS_API))
