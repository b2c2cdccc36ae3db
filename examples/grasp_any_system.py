"""Grasp stability, contact forces and friction for any system (Section III-D).

The analyses of :mod:`manipulability.grasping` take a system, the column block of
the held object's twist and the contacts. Here they run on the general multibody
builder: three fingers holding an object, and a quadruped standing on the ground
(its trunk is the "object", its feet the contacts).
"""

import numpy as np

from manipulability import grasping
from manipulability.multibody import library as lib

np.set_printoptions(precision=4, suppress=True)

# -- three RRR fingers, frictional point contacts (mu = 0.5)
hand = lib.three_finger_grasp()
q = lib.three_finger_configuration()
jac = hand.jacobians(q)
kw = {"object": "object", "contacts": hand.contacts}
stab = grasping.grasp_stability(jac, **kw)
print("three fingers:", stab.message)
print("  ", stab.decision.describe())
print("  ", grasping.grasp_manipulability(jac, **kw).message)
weight = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.5])  # the fingers carry 0.5 N upwards
st = grasping.grasp_statics(jac, weight, **kw)
print("   minimum-norm contact forces (f_t1, f_t2, f_n per contact):")
print("  ", st.components.reshape(3, 3))
print(f"   internal (squeeze) forces: {st.internal_basis.shape[1]}; squeeze-ellipsoid "
      f"semi-axes: {grasping.squeeze_ellipsoid(jac, **kw).lengths[:3]}")
fr = grasping.friction_feasibility(jac, weight, method="socp", max_normal_force=2.0, **kw)
print(f"   holding it with f_n <= 2 N: feasible {fr.feasible}, margin {fr.margin:.4f} N")

# -- a quadruped standing: the ground pushes the feet, the trunk is held
dog = lib.quadruped()
q = lib.quadruped_configuration()
jac = dog.jacobians(q)
kw = {"object": "trunk", "contacts": dog.contacts}
print("\nquadruped:", grasping.grasp_stability(jac, **kw).message)
mg = 120.0  # newtons
st = grasping.grasp_statics(jac, [0, 0, 0, 0, 0, mg], **kw)
print("   feet forces (ground on foot: f_t1, f_t2, f_n):")
print("  ", st.components.reshape(4, 3))
print(f"   indeterminate internal forces: {st.internal_basis.shape[1]}")
fr = grasping.friction_feasibility(jac, [0, 0, 0, 0, 0, mg], method="socp",
                                   max_normal_force=mg, **kw)
print(f"   standing under gravity: feasible {fr.feasible}, margin {fr.margin:.3f} N "
      f"(mu m g / 4 = {dog.contacts[0].model.mu * mg / 4:.3f} N)")
push = np.array([0, 0, 0, 0.8 * mg, 0, mg])  # a side push beyond mu m g = 0.6 m g
fr = grasping.friction_feasibility(jac, push, normalization="total_normal",
                                   max_normal_force=mg, **kw)
print(f"   pushed sideways with 0.8 m g: feasible {fr.feasible}, margin {fr.margin:.3f} N")
