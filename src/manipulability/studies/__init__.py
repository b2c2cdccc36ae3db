"""Workspace, path and design studies: maps, singularity crossings, synthesis.

* :mod:`~manipulability.studies.maps` — indices over a grid of task poses or active
  values, singularity loci located between grid points, the reachable boundary,
  global indices (:func:`workspace_map`, :func:`global_indices`).
* :mod:`~manipulability.studies.paths` — does a motion cross a singularity?
  (:func:`check_path`).
* :mod:`~manipulability.studies.design` — parametric families and optimisation of a
  workspace objective (:func:`optimize`, :func:`scan`).
* :mod:`~manipulability.studies.results` — sweep results as tables, xarray Datasets
  and Zarr groups; :func:`open_study` reads a sweep store.

See docs/studies.md.
"""

from __future__ import annotations

from .paths import Event, Path, PathResult, check_path

__all__ = ["Event", "Path", "PathResult", "check_path"]
