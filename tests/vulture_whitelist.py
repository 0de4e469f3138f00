"""Reviewed false positives of vulture (tests/test_code_health.py): names used where vulture cannot see.

Each line names the object and why it is used.
"""
# ruff: noqa
# fmt: off
import dem_terrains
import dem_terrains.release
import dem_terrains.sampler
import mps.granular.blocks
import mps.granular.contact
import runout
import runout.accuracy.effect_probes
import runout.glide.record

dem_terrains.__getattr__, dem_terrains.__dir__     # PEP 562 module attributes (lazy exports)
runout.__getattr__, runout.__dir__                 # PEP 562 module attributes (lazy point-mass API)
run_benchmark                                      # called by name: runout/cli/commands/bench.py BENCHMARKS
OFF_SCREEN                                         # pyvista.OFF_SCREEN, a setting read by pyvista
focal_point                                        # pyvista camera attribute, read by pyvista
formatter_class                                    # argparse parser attribute, read by argparse
__wrapped__                                        # functools.wraps protocol (effect_probes counters)
mps.granular.contact.WALL_CENTER, mps.granular.contact.WALL_U, mps.granular.contact.WALL_W  # column names of the wall array layout (its documentation)
runout.glide.record.GlideRun.factor_error          # dataclass field (filled by the constructor, saved by the cache)
pytestmark                                         # pytest module marker
terminal                                           # hypothesis / pytest attribute set on objects
dem_terrains.sampler.INLINE_BODIES                 # used by runout.pointmass.dispatch (excluded from the scan until merged)
mps.granular.contact.contact_row, mps.granular.blocks.COLOURS  # bound by name in the generated kernels of mps.granular.specialised
dem_terrains.release.ERODIBLE_DEPTH               # field name used by runout.flow.effects (excluded from the scan until clean)
runout.accuracy.effect_probes.pointmass_law_calls  # called by name in the probe subprocess (effect_probes.pointmass_counts)
