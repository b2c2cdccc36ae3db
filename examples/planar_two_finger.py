"""Paper Section IV-A (Figs. 4-5): two planar 2R fingers holding a bar.

Geometry (our choice; the paper gives no numbers): finger bases at (-1, 0) and
(1, 0), unit links, first links vertical, second links at +-45 degrees towards the
centre, so the tips touch the underside of a horizontal bar at
(-(1 - sqrt(2)/2), 1 + sqrt(2)/2) and (1 - sqrt(2)/2, 1 + sqrt(2)/2). The task is
the translational velocity of the bar's midpoint between the contacts.

Two models are built:

* physical (``Grasp``): the bar is free to rotate, every twist is referred to one
  point (lever arms included); contacts are planar pivots, or welded;
* as printed (``planar_grasp_as_printed``, eqs. 31-32): A^(c) has zero orientation
  rows, so the bar cannot rotate.

Both show the paper's result: with pivoting the ellipse is 2-D (x and y); without
pivoting it is a horizontal segment (x only) although there are no passive joints
and eq. (24)'s J̄_T = J_Ta has full rank: the constraints restrict the finger rates
(definition 20).
"""

import numpy as np

import manipulability as mp
from manipulability.mechanisms.grasp import paper_two_finger_as_printed, paper_two_finger_grasp

np.set_printoptions(precision=4, suppress=True)
g = paper_two_finger_grasp()
p1, p2 = (np.asarray(c.point) for c in g.contacts)
print(f"contacts {p1}, {p2}; task point {np.asarray(g.task_point)}")


def report(name, res):
    e = res.velocity_ellipsoid
    print(f"\n{name}")
    print(f"  ellipse semi-axes {e.lengths}, axes (columns)\n{np.round(e.axes, 4)}")
    print(f"  rank of eq. (24) J̄_T: {np.linalg.matrix_rank(res.jbar)}")
    print(f"  unstable {bool(res.is_unstable)}, unmanipulable {bool(res.is_unmanipulable)}, "
          f"over-actuated {bool(res.is_over_actuated)}")


for piv, label in ((True, "pivoting"), (False, "no pivoting (welded)")):
    g = paper_two_finger_grasp(pivoting=piv)
    print(f"\n[physical, {label}] passive joints: {g.n_passive}")
    report(f"physical model, {label}", g.analyze())

for piv in (True, False):
    report(f"as printed (eqs. 31-32), {'pivoting' if piv else 'no pivoting'}",
           mp.analyze(*paper_two_finger_as_printed(pivoting=piv)))
