"""The 6-DOF Gough–Stewart platform of the paper's Section IV-C (Figs. 9–11).

Run:  python examples/stewart_paper_iv_c.py

Prints, for the three configurations of Section IV-C, the principal-axis lengths
of the translational velocity ellipsoid of the task point next to the paper's
printed values, the condition number and the longest axis of case 3.

Choices we had to make (the paper does not state them; none is fitted to the
printed numbers):

* Top plate and pairing: the medial triangle of the base (sides √5/2 ≈ 1.12,
  1.12 and 1, exactly the printed dimensions), each top node over the midpoint of
  a base edge and joined to both ends of that edge: the octahedron of Fig. 3.
* Height: the task point 1 above the base plane (the base's half-width; a round
  number, not a fit). A table at the end shows how the lengths change with height.
* Cases 2 and 3 rotate the platform (the task frame is attached to it) about the
  task point.
* Task: the linear velocity of the named task point through the A_i of eq. (4).
  Eq. (37) as printed gives the velocity of the centroid of the leg tips instead;
  its lengths are printed too.
"""

from __future__ import annotations

import numpy as np

from manipulability.mechanisms.stewart import (
    GoughStewart,
    paper_stewart_cases,
    translational_axis_lower_bound,
)

PAPER_CASE3_AXIS = np.array([-0.54, 0.12, -0.83])
PAPER_CASE3_COND = 3.78


def fmt(v: np.ndarray, digits: int = 3) -> str:
    return "{" + ", ".join(f"{x:.{digits}f}" for x in v) + "}"


def main() -> None:
    bound = translational_axis_lower_bound()
    print("Gough–Stewart platform, Section IV-C (octahedral 3-3, height 1)")
    print(f"{'case':<7}{'description':<48}{'ours':<25}{'eq. (37) as printed':<25}paper")
    cases = paper_stewart_cases()
    printed = paper_stewart_cases(task="as_printed")
    results = []
    for case, lit in zip(cases, printed, strict=True):
        res = case.analyze()
        res_lit = lit.analyze()
        results.append(res)
        print(f"{case.name:<7}{case.description:<48}{fmt(res.velocity_ellipsoid.lengths):<25}"
              f"{fmt(res_lit.velocity_ellipsoid.lengths):<25}"
              f"{fmt(np.array(case.reference['paper_lengths']['value']), 2)}")
    e3 = results[2].velocity_ellipsoid
    axis_world = np.asarray(e3.axes)[:, 0]
    axis_world = axis_world * np.sign(axis_world @ PAPER_CASE3_AXIS)
    axis_task = cases[2].extras["rotation"].T @ axis_world
    print()
    print(f"case 3 condition number: ours {float(e3.condition_number):.2f}, "
          f"paper {PAPER_CASE3_COND}")
    print(f"case 3 longest axis: ours {np.round(axis_world, 3)} (world axes), "
          f"{np.round(axis_task, 3)} (task-frame axes); paper {PAPER_CASE3_AXIS}")
    print()
    print(f"Bound: with unit-norm leg rates every axis is >= 1/sqrt(6) = {bound:.3f} "
          "for ANY six-leg platform")
    print("(the translation u needs leg rates e_i·u, of norm <= sqrt(6)). The paper's case 2")
    print(f"prints 0.29 < {bound:.3f}, so it cannot come from the stated definitions.")
    print()
    print("Sensitivity to the unstated height (information only, nothing is fitted):")
    plat = GoughStewart.paper_iv_c()
    print(f"{'height':<8}{'case 1':<25}{'case 2':<25}{'case 3':<25}")
    for h in (0.5, 0.75, 1.0, 1.5, 2.0, 3.0):
        row = []
        for c in paper_stewart_cases(height=h):
            jf = plat.closed_form_jacobian(c.extras["position"], c.extras["rotation"])
            row.append(fmt(np.linalg.svd(jf, compute_uv=False)))
        print(f"{h:<8}{row[0]:<25}{row[1]:<25}{row[2]:<25}".rstrip())
    print()
    print("Honest summary: none of the printed triples is reproduced. Our case 1 is "
          "{0.839, 0.750, 0.625}")
    print("against {1.78, 1.43, 0.81}; rotating 22.5° about the vertical barely changes our")
    print("ellipsoid (case 3), while the paper reports a 5.62 axis. Case 2 is excluded by the bound.")


if __name__ == "__main__":
    main()
