"""Two 6R arms holding a box rigidly (paper Fig. 1): a grasp with rigid contacts.

Prints the box's velocity ellipsoid (all six twist components at the box centre,
unit joint-rate norm over all twelve joints, taken over the feasible rates only)
and the internal-force ellipsoid: the squeeze/twist wrenches the arms exert on the
box with no net load, per unit joint-torque norm.
"""

import numpy as np

import manipulability as mp
from manipulability.chains import SerialChain
from manipulability.mechanisms.grasp import Contact, Finger, Grasp

np.set_printoptions(precision=4, suppress=True)


def arm_6r(base_y):
    dh = np.array([  # d, theta offset, a, alpha (standard DH, PUMA-like)
        [0.4, 0.0, 0.0, np.pi / 2],
        [0.0, 0.0, 0.4, 0.0],
        [0.0, np.pi / 2, 0.0, np.pi / 2],
        [0.4, 0.0, 0.0, -np.pi / 2],
        [0.0, 0.0, 0.0, np.pi / 2],
        [0.1, 0.0, 0.0, 0.0],
    ])
    base = np.eye(4)
    base[1, 3] = base_y
    return SerialChain.from_dh(dh, base=base)


a, b = arm_6r(-0.5), arm_6r(0.5)
qa = np.array([0.3, 0.4, -0.5, 0.2, 0.6, -0.1])
qb = np.array([-0.3, 0.5, -0.4, -0.2, 0.7, 0.2])
pa, pb = a.forward(qa)[:3, 3], b.forward(qb)[:3, 3]
g = Grasp([Finger.from_chain(a, qa, name="left"), Finger.from_chain(b, qb, name="right")],
          [Contact(0, pa, None, "rigid"), Contact(1, pb, None, "rigid")],
          task_point=0.5 * (pa + pb))
print("grippers at", pa, pb, "; box centre", g.task_point)
res = g.analyze()
e = res.velocity_ellipsoid
print("box velocity ellipsoid [w; v] semi-axes:", e.lengths)
print("  first axis:", e.axes[:, 0])
for f in res.singularities:
    print("  finding:", f.message)
sq = g.squeeze_ellipsoid()
print("internal-force ellipsoid (f_T = 0), semi-axes:", sq.lengths[:6])
print("  first axis (left tau, left f, right tau, right f):", sq.axes[:, 0])
held = mp.internal_force_ellipsoid(g.system.J_C, g.system.J_T, g.system.active)
print("eq. (30) with the box held still (core, task='held'), semi-axes:", held.lengths)
