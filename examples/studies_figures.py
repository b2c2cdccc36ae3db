"""The figures of docs/studies.md: a workspace map, a path check, two design studies.

    python examples/studies_figures.py [OUTDIR]      # default docs/figures
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from manipulability.multibody import library as lib
from manipulability.studies import check_path
from manipulability.studies import design as D
from manipulability.studies.maps import global_indices, workspace_map
from manipulability.studies.plots import map_figure, plot_design, plot_path


def main(outdir: str = "docs/figures") -> None:
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    mech = lib.five_bar()
    q0 = lib.five_bar_configuration(mech, (0.0, 1.2), elbows=(-1, 1))
    wmap = workspace_map(mech, {"vx": np.linspace(-1.2, 1.2, 81),
                                "vy": np.linspace(-0.3, 2.4, 91)}, q0=q0)
    print(global_indices(wmap, near=0.05))
    map_figure(wmap).savefig(out / "studies_five_bar_map.png", dpi=100)

    res = check_path(mech, [[-0.3, 0.4], [0.3, 1.1]], q0=lib.five_bar_configuration(
        mech, (-0.3, 0.4), elbows=(-1, 1)), samples=101, tol=1e-9)
    print(res.summary())
    plot_path(res).savefig(out / "studies_five_bar_path.png", dpi=100)

    fam = D.family("five-bar")
    ws = D.disc((0.0, 1.3), 0.3)
    study = D.optimize(fam, ws, free=("proximal", "distal"), fixed={"base": 1.0},
                       bounds={"proximal": (0.6, 2.0), "distal": (0.6, 2.0)}, maxiter=30,
                       popsize=10, scan_points=29)
    print(study.to_dict())
    fig = Figure(figsize=(12.0, 5.2), layout="constrained")
    plot_design(study, ax=fig.add_subplot(1, 2, 1), history_ax=fig.add_subplot(1, 2, 2))
    fig.savefig(out / "studies_five_bar_design.png", dpi=100)

    gs = D.family("gough-stewart-6-6")
    cube = D.box([-0.2, -0.2, 0.8], [0.2, 0.2, 1.2], 3)
    study = D.optimize(gs, cube, objective="gci", free=("platform_radius", "platform_half_angle"),
                       bounds={"platform_radius": (0.2, 1.2)}, maxiter=30, popsize=10,
                       scan_points=25)
    print(study.to_dict())
    fig = Figure(figsize=(12.0, 5.2), layout="constrained")
    plot_design(study, ax=fig.add_subplot(1, 2, 1), history_ax=fig.add_subplot(1, 2, 2))
    fig.savefig(out / "studies_stewart_design.png", dpi=100)


if __name__ == "__main__":
    main(*sys.argv[1:])
