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
import runout.analysis.aimec
import runout.flow.scene
import runout.glide.record
import runout.hazard.calibrate
import runout.hazard.releases
import runout.hazard.scene
import runout.pointmass.api
import runout.pointmass.layout
import runout.pointmass.scene
import runout.pointmass.surfaces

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
runout.peers.lammps.side_by_side, runout.peers.lammps.NAME  # the peer interface, called by name by runout bench peers
dem_terrains.release.ERODIBLE_DEPTH               # field name used by runout.flow.effects (excluded from the scan until clean)
runout.accuracy.effect_probes.pointmass_law_calls  # called by name in the probe subprocess (effect_probes.pointmass_counts)
runout.analysis.aimec.RunoutAlongThalweg.z_release_m, runout.analysis.aimec.RunoutAlongThalweg.z_runout_m  # dataclass fields, read through to_dict()
runout.analysis.aimec.RunoutAlongThalweg.x_runout_m, runout.analysis.aimec.RunoutAlongThalweg.y_runout_m    # dataclass fields, read through to_dict()
runout.hazard.calibrate.Calibration.residual_deg, runout.hazard.calibrate.Calibration.residual_mps  # dataclass fields of the calibration report
runout.hazard.releases.ReleaseRegion.fall_y        # dataclass field (the fall direction's y, next to fall_x)
runout.flow.scene.MODEL, runout.hazard.scene.MODEL, runout.pointmass.scene.MODEL  # the registered ModelSpec (register_model at import)
runout.pointmass.api.load_release, runout.pointmass.api.run_ensemble  # public Python API (README example)
runout.pointmass.api.PathResult.max_pressure, runout.pointmass.api.PathResult.write_geotiffs  # public Python API
runout.pointmass.api.EnsembleResult.write_geotiffs  # public Python API (README example)
runout.pointmass.layout.N_STATE, runout.pointmass.layout.N_DERIV, runout.pointmass.layout.N_GRID  # record sizes (layout documentation)
runout.pointmass.layout.D_X, runout.pointmass.layout.D_Y, runout.pointmass.layout.D_U, runout.pointmass.layout.D_W, runout.pointmass.layout.D_S  # derivative indices (layout documentation)
runout.pointmass.surfaces.T_BOWL, runout.pointmass.surfaces.T_RETIRED, runout.pointmass.surfaces.T_COEFF  # terrain codes of the bowl, the retired code 0 and the DEM (the table of codes)
runout.pointmass.kernel._row_values_impl, runout.pointmass.surfaces._table_view_impl, runout.pointmass.surfaces._surface_inline_impl  # numba @overload implementations (registered by the decorator)
on_start, on_end                                   # numba.core.event.Listener methods, called by numba (runout/progress.py)
