"""What the machine demos share: the scene a demo runs, chosen by environment variables.

Every demo of the first paper's machines (demos/corner_holes_4.py, ...) runs one scene with
:func:`hydrofold.run.run_scene` and prints :func:`hydrofold.io.summary.run_summary`; the
variables below (each demo's "Running it" section) pick a smaller or a different run:

- ``HYDROFOLD_DEMO_CI=1``: the scene's coarse ``NAME-ci`` version (what the tests run);
- ``HYDROFOLD_DEMO_MU_END``: where the path stops (kT), default the scene's;
- ``HYDROFOLD_DEMO_BRANCH``: ``+`` or ``-``, the side of each bifurcation to follow
  (``[loading] branch``), default the scene's;
- ``HYDROFOLD_DEMO_OUT``: the results folder, default ``results/demo-NAME``.
"""

from __future__ import annotations

import os
from pathlib import Path

from hydrofold.scene import Scene, load_scene


def demo_scene(name: str) -> tuple[Scene, Path]:
    """The scene ``name`` (or ``name-ci``) with the demo variables' changes, and the folder
    its results go to."""
    ci = os.environ.get("HYDROFOLD_DEMO_CI", "0") == "1"
    overrides = []
    if mu_end := os.environ.get("HYDROFOLD_DEMO_MU_END"):
        overrides.append(("loading.mu_end", float(mu_end)))
    if branch := os.environ.get("HYDROFOLD_DEMO_BRANCH"):
        overrides.append(("loading.branch", branch))
    out = Path(os.environ.get("HYDROFOLD_DEMO_OUT", f"results/demo-{name}"))
    return load_scene(f"{name}-ci" if ci else name, overrides), out
