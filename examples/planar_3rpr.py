"""The planar 3-RPR platform of the paper's Section IV-B (Figs. 6–8).

Run:  python examples/planar_3rpr.py

* Fig. 6: stable configurations — the ellipse of the platform centre's velocity
  for unit-norm leg rates, from the physical model and from eq. (34) as printed
  (which freezes the platform's rotation and is therefore over-actuated).
* Fig. 7: an unstable configuration (our design: equal vertical legs, leg 3 hung
  from a ceiling), with the paper's passive-only motion θ̇1 = θ̇2 = −θ̇3 = 1 as
  witness of a pure horizontal task motion.
* Fig. 8: the platform slid sideways by δ; the ellipse's x axis grows like 1/δ.

The paper prints no dimensions for these figures, so the geometries are ours.
"""

from __future__ import annotations

import numpy as np

import manipulability as mp
from manipulability.mechanisms.planar_platform import (
    FIG7_PASSIVE_MOTION,
    fig6_configurations,
    fig7_configuration,
    fig8_configurations,
)


def fmt(v: np.ndarray) -> str:
    return "{" + ", ".join(f"{x:.3f}" for x in v) + "}"


def main() -> None:
    print("Fig. 6 — stable configurations (axis lengths of the centre's velocity ellipse)")
    print(f"{'configuration':<34}{'physical':<20}{'eq. (34) as printed':<22}findings (as printed)")
    for config in fig6_configurations():
        phys = config.jacobians().analyze()
        lit = config.jacobians(model="as_printed").analyze()
        kinds = ", ".join(sorted(k.value for k in lit.kinds)) or "none"
        if phys.kinds:
            raise RuntimeError(f"{config.name} should be stable; found {sorted(phys.kinds)}")
        print(f"{config.name:<34}{fmt(phys.velocity_ellipsoid.lengths):<20}"
              f"{fmt(lit.velocity_ellipsoid.lengths):<22}{kinds}")
    print()

    config = fig7_configuration()
    jac = config.jacobians()
    res = jac.analyze()
    print("Fig. 7 — unstable configuration")
    print("  findings:", ", ".join(sorted(k.value for k in res.kinds)))
    print("  velocity ellipse lengths:", res.velocity_ellipsoid.lengths)
    print("  unstable task direction:", np.round(res.unstable_directions[:, 0], 12))
    print("  passive-only motion [ḋ1 ḋ2 ḋ3 θ̇1 φ̇1 θ̇2 φ̇2 θ̇3 φ̇3] =", FIG7_PASSIVE_MOTION)
    print("    J_C @ motion =", np.round(jac.J_C @ FIG7_PASSIVE_MOTION, 12))
    print("    task velocity J_T @ motion =", np.round(jac.J_T @ FIG7_PASSIVE_MOTION, 12),
          "(pure horizontal)")
    print("  x force cannot be resisted: unresisted part of f_T = [1, 0] is",
          np.round(res.statics([1.0, 0.0]).unresisted, 12))
    print()

    print("Fig. 8 — approaching Fig. 7 (platform slid sideways by δ)")
    print(f"{'δ':<8}{'lengths':<24}{'δ · longest':<14}long axis")
    for c in fig8_configurations([0.4, 0.2, 0.1, 0.05, 0.01, 0.001]):
        j = c.jacobians()
        r = mp.analyze(j.J_C, j.J_T, j.active)
        e = r.velocity_ellipsoid
        axis = np.asarray(e.axes)[:, 0]
        print(f"{c.position[0]:<8g}{fmt(e.lengths):<24}{c.position[0] * float(e.max_length):<14.4f}"
              f"{np.round(axis * np.sign(axis[0]), 4)}")


if __name__ == "__main__":
    main()
