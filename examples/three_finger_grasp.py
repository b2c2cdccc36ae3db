"""A three-finger spatial grasp with point contacts with friction (Sections II-B, III-D).

Three 3R fingers placed 120 degrees apart around the z axis touch the object at
their tips; the contact normals point towards the z axis. The grasp is stable and
manipulable, has three squeeze directions (N(J_Cpᵀ) of dimension 3) that the
finger torques control, and internal forces keep every contact strictly inside
its friction cone. Two opposed fingers, for comparison, are unstable: the object
can spin about the line through the contacts, and there is one squeeze direction.
"""

import numpy as np

from manipulability.chains import SerialChain
from manipulability.mechanisms.grasp import Contact, Finger, Grasp
from manipulability.spatial import rotation_about

np.set_printoptions(precision=4, suppress=True)


def finger_3r(angle):
    r = rotation_about([0.0, 0.0, 1.0], angle)
    base, j3, tip = r @ [0.15, 0, 0], r @ [0.09, 0, 0.04], r @ [0.05, 0, 0.01]
    axes = [np.array([0.0, 0.0, 1.0]), r @ [0, 1.0, 0], r @ [0, 1.0, 0]]
    screws = np.array([np.concatenate([w, -np.cross(w, p)])
                       for w, p in zip(axes, [base, base, j3], strict=True)])
    home = np.eye(4)
    home[:3, :3], home[:3, 3] = r, tip
    return SerialChain.from_screws(screws, home)


def grasp(angles, qs, mu=0.5):
    fingers, contacts = [], []
    for i, (a, q) in enumerate(zip(angles, qs, strict=True)):
        ch = finger_3r(a)
        fingers.append(Finger.from_chain(ch, q, name=f"finger{i}"))
        p = ch.forward(q)[:3, 3]
        contacts.append(Contact(i, p, -np.array([p[0], p[1], 0.0]), "point_with_friction", mu=mu))
    centre = np.mean([c.point for c in contacts], axis=0)
    return Grasp(fingers, contacts, task_point=centre)


g3 = grasp([0.0, 2.1, 4.0], [[0.1, -0.2, 0.3], [0.0, 0.1, -0.1], [0.2, 0.0, 0.1]])
print("three fingers, generic configuration")
print(" ", g3.stability().message)
print(" ", g3.manipulability().message)
res = g3.analyze()
print(f"  core: unstable {bool(res.is_unstable)}, unmanipulable {bool(res.is_unmanipulable)}")
st = g3.statics()
m = g3  # the grasp matrices J, B, A, ... (g3.system.extras)
print(f"  squeeze directions: {st.internal_basis.shape[1]}, controlled by the torques: "
      f"{np.linalg.matrix_rank(m.J.T @ m.B @ st.internal_basis)}")
print(f"  squeeze-force ellipsoid semi-axes (N per unit torque norm): "
      f"{g3.squeeze_ellipsoid().lengths[:3]}")
for method in ("lp", "socp"):
    fr = g3.friction_feasibility(method=method, max_normal_force=1.0)
    print(f"  friction (mu = 0.5, f_n <= 1 N) by {fr.method}:\n"
          f"    feasible {fr.feasible}, margin {fr.margin:.4f} N (optimum <= {fr.upper_bound:.4f})")
load = np.array([0, 0, 0, 0, 0, 0.5])  # hold 0.5 N of weight: fingers push up
fr = g3.friction_feasibility(load, method="socp", max_normal_force=2.0)
print(f"  holding 0.5 N against gravity with f_n <= 2 N: feasible {fr.feasible}, "
      f"margin {fr.margin:.4f} N")

g2 = grasp([0.0, np.pi], [[0.0, 0.0, 0.0]] * 2)
print("\ntwo opposed fingers")
s2 = g2.stability()
print(" ", s2.message)
print("  witness twist [w; v] at the task point:", s2.directions[:, 0])
print("  squeeze directions:", g2.statics().internal_basis.shape[1],
      "(components f_t1, f_t2, f_n per contact):", g2.statics().internal_basis[:, 0])
