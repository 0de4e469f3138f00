"""Point-mass kernels compile in a background process while the other models' tests run
(runout/accuracy/warm.py); the point-mass tests wait for it (fixtures in runout/accuracy/warm_fixtures.py)."""

from runout.accuracy.warm_fixtures import *  # noqa: F401,F403  (the session fixture and pointmass_kernels)
