"""Point-mass kernels compile in a background process while the other models' tests run; the
point-mass tests wait for it (tests/pointmass_warm.py)."""

from pointmass_warm import *  # noqa: F401,F403  (the session fixture and pointmass_kernels)
