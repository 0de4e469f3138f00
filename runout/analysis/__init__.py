"""Runout analysis shared by models and studies: AvaFrame's ana3AIMEC definitions along a thalweg.

A lower layer than the models (``runout.pointmass``, ``runout.flow``) and the studies
(``runout.hazard``): it imports ``dem_terrains``, numpy, scipy, rasterio and ``runout.errors``/``io`` only.

* :mod:`runout.analysis.thalweg`: :class:`Thalweg` (polyline, arc length, projection of points);
* :mod:`runout.analysis.aimec`: :func:`runout_along_thalweg` (s_runout, ΔS_xy, runout angle of a peak
  field), :func:`footprint_overlap` / :func:`footprint_iou` (areas above a threshold and their IoU);
* :mod:`runout.analysis.frame`: :class:`ThalwegFrame` (the nodes of a terrain projected once) and
  :func:`runout_on_terrain` (the runout of a node field in one call);
* :mod:`runout.analysis.reference`: an AvaFrame reference result (peak rasters on our grid, its AIMEC
  summary).
"""
