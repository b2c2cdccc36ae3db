"""Capacity polytopes beside the ellipsoids, over the mechanism (docs/polytopes.md).

Writes four figures into docs/figures (or the folder given as the first argument):

* polytope_five_bar.png — the five-bar's velocity polytope (unit motor rates: the
  image of the square under J̄_T) and force polytope (unit motor torques) over the
  mechanism, each with its ellipse;
* polytope_3rpr_fig7.png — the 3-RPR at its unstable pose: the velocity polytope is
  a band, unbounded along the unstable direction; the force polytope is a segment;
* polytope_two_finger.png — the two-finger bar's force polytope with and without
  the redistribution of the squeeze force;
* polytope_stewart_3d.png — the paper's Gough–Stewart platform (case 1) with its
  translational velocity polytope and ellipsoid at the task point.
"""

import sys
from pathlib import Path

import numpy as np

from manipulability import models
from manipulability.mechanisms.planar_platform import fig7_configuration
from manipulability.plot import mechanism_drawing, plot_3rpr, plot_planar_mechanism, plot_stewart
from manipulability.plot_polytope import draw_polygon, draw_polytope_3d
from manipulability.polytope import force_polytope, velocity_polytope

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[1] / "docs" / "figures"
out.mkdir(parents=True, exist_ok=True)


def planar(name, title, *, force_internal=None, vscale=None, fscale=None):
    s = models.get(name)
    res = s.analyze()
    drawing = mechanism_drawing(s.mechanism, np.asarray(s.q))
    tp = drawing["task_point"][:2]
    links = [p[:, :2] for p in drawing["links"]]
    bodies = [p[:, :2] for p in drawing["bodies"]]
    ax = plot_planar_mechanism(links=links, bodies=bodies, task_point=tp,
                               joints=drawing["joints"][:, :2], ground=drawing["ground"][:, :2],
                               velocity=res.velocity_ellipsoid if vscale else None,
                               force=res.force_ellipsoid if fscale else None,
                               velocity_scale=vscale, force_scale=fscale, title=title)
    if vscale:
        draw_polygon(velocity_polytope(s), center=tp, scale=vscale, ax=ax, color="tab:blue",
                     label="velocity polytope, |rates| ≤ 1")
    if fscale:
        draw_polygon(force_polytope(s), center=tp, scale=fscale, ax=ax, color="tab:red",
                     label="force polytope, |torques| ≤ 1")
        if force_internal:
            draw_polygon(force_polytope(s, internal_forces=False), center=tp, scale=fscale,
                         ax=ax, color="tab:gray", linestyle="--",
                         label="force polytope without internal forces")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, fontsize=8)
    return ax


ax = planar("five-bar", "five-bar: velocity (blue) and force (red) polytopes and ellipses",
            vscale=0.25, fscale=0.25)
ax.figure.savefig(out / "polytope_five_bar.png", dpi=110)

s = models.get("3rpr-fig7")
tp = np.asarray(s.extras["task_point"])
ax = plot_3rpr(fig7_configuration(), velocity_scale=0.5, force_scale=0.5,
               title="3-RPR at the unstable pose of Fig. 7 (unit leg rates and forces)")
draw_polygon(velocity_polytope(s), center=tp, scale=0.5, ax=ax, color="tab:blue",
             inf_length=1.3, label="velocity polytope (unbounded along the unstable direction)")
draw_polygon(force_polytope(s), center=tp, scale=0.5, ax=ax, color="tab:red",
             label="force polytope (flat: no force along it)")
ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=8)
ax.figure.savefig(out / "polytope_3rpr_fig7.png", dpi=110)

ax = planar("two-finger-grasp", "two-finger bar: force polytope with and without\n"
            "the redistribution of the squeeze force", fscale=0.09, force_internal=True)
ax.figure.savefig(out / "polytope_two_finger.png", dpi=110)

s = models.get("gough-stewart-paper-case1")
v = velocity_polytope(s)
ax = plot_stewart(s.mechanism, s.extras["position"], s.extras["rotation"],
                  ellipsoid=s.analyze().velocity_ellipsoid, scale=0.15,
                  title="Gough–Stewart (case 1): velocity polytope and ellipsoid, |leg rates| ≤ 1")
draw_polytope_3d(v, center=np.asarray(s.extras["task_point"]), scale=0.15, ax=ax,
                 label="velocity polytope at the task point, drawn ×0.15")
ax.legend(loc="upper left", fontsize=8)
ax.figure.savefig(out / "polytope_stewart_3d.png", dpi=110)
print(f"figures written to {out}")
