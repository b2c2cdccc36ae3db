"""Figures in the style of the paper's Figs. 5–11 (needs the ``plot`` extra, matplotlib).

Every function takes ``ax=None`` (a new Axes is made when none is given) and
returns the Axes it drew on. matplotlib is imported only when a function is
called; without a display it uses the Agg backend.

How singular ellipses are drawn, so that the picture shows the singularity:

* a **zero-length** (degenerate) axis: the ellipse collapses to a segment with
  end ticks (an unmanipulable direction for velocities);
* an **infinite** axis: open lines with arrowheads at both ends and an ``∞``
  mark (an unstable direction): a band when the other axis is finite, a single
  line when it is zero.

Velocity and force ellipses live in different units from the mechanism; when
they are drawn on a mechanism they are scaled so that their largest finite
semi-axis is a fixed fraction of the mechanism's size, and the legend states the
scale (``drawn ×s``).

Functions
---------
new_axes
    An Axes on a new figure not managed by pyplot (for scripts and files).
draw_ellipse
    A 2-D velocity or force ellipse (zero and infinite axes included).
plot_planar_mechanism
    Links, joints, ground, bodies and the ellipses at the task point.
plot_3rpr
    A planar 3-RPR configuration with its ellipses (Figs. 6–8).
plot_planar_grasp
    A planar grasp (fingers, contacts, object) with its ellipses (Fig. 5).
plot_ellipsoid_3d
    A spatial ellipsoid with its three principal-plane ellipses (Figs. 9–11).
plot_principal_ellipses
    The three principal-plane ellipses drawn flat, lengths annotated.
plot_stewart
    A Gough–Stewart platform in 3-D with its ellipsoid at the task point.
plot_mechanism_3d
    Any spatial mechanism of the general builder in 3-D with its ellipsoid.
model_figure
    The figure ``manip plot MODEL`` saves for a built-in model.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .ellipsoid import Ellipsoid
from .errors import InputError

FloatArray = NDArray[np.float64]

__all__ = [
    "FORCE_COLOR",
    "VELOCITY_COLOR",
    "draw_ellipse",
    "model_figure",
    "new_axes",
    "plot_3rpr",
    "plot_ellipsoid_3d",
    "plot_mechanism_3d",
    "plot_planar_grasp",
    "plot_planar_mechanism",
    "plot_principal_ellipses",
    "plot_stewart",
]

VELOCITY_COLOR = "tab:blue"
FORCE_COLOR = "tab:red"
_PLANE_COLORS = ("tab:blue", "tab:orange", "tab:green")
_LINK_COLOR = "0.15"
_BODY_COLOR = "0.82"


def _matplotlib() -> Any:
    """Import matplotlib; choose Agg when there is no display and none was chosen."""
    try:
        import matplotlib
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise InputError("plotting needs matplotlib: pip install 'manipulability[plot]'") from exc
    headless = (sys.platform.startswith("linux") and not os.environ.get("DISPLAY")
                and not os.environ.get("WAYLAND_DISPLAY"))
    if headless and "matplotlib.pyplot" not in sys.modules and not os.environ.get("MPLBACKEND"):
        matplotlib.use("Agg")
    return matplotlib


def new_axes(*, projection: str | None = None, figsize: tuple[float, float] = (6.4, 5.2)) -> Any:
    """An Axes on a new :class:`matplotlib.figure.Figure` that pyplot does not track.

    Such figures are freed when no longer referenced (nothing accumulates in
    long scripts); save them with ``ax.figure.savefig(path)``.
    """
    _matplotlib()
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    return fig.add_subplot(projection=projection)


def _axes(ax: Any, projection: str | None = None) -> Any:
    if ax is not None:
        if projection == "3d" and getattr(ax, "name", "") != "3d":
            raise InputError("this plot needs a 3-D Axes (projection='3d'); got a 2-D one")
        return ax
    if "matplotlib.pyplot" in sys.modules:  # interactive use: let pyplot show it
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=(6.4, 5.2), layout="constrained")
        return fig.add_subplot(projection=projection)
    return new_axes(projection=projection)


def _component_labels(e: Ellipsoid) -> tuple[str, ...]:
    """Axis labels naming what a component axis is: a task twist component for
    velocities (``vx (task twist)``), a task wrench component for forces
    (``fx (task wrench)``)."""
    from .report import wrench_labels

    labels = tuple(e.labels) if e.labels else tuple(f"x{i + 1}" for i in range(e.dim))
    if e.kind in ("force", "internal force"):
        return tuple(f"{lab} (task wrench)" for lab in wrench_labels(labels) or labels)
    if e.kind == "velocity":
        return tuple(f"{lab} (task twist)" for lab in labels)
    return tuple(f"{lab} ({e.kind})" for lab in labels)


_WORLD_LABELS = ("x (world)", "y (world)", "z (world)")


def _wrap(text: str, ax: Any, *, fontsize: float = 10.0) -> str:
    """``text`` wrapped to the width of ``ax`` (long titles are never cut)."""
    import textwrap

    try:
        width_in = ax.get_position().width * ax.figure.get_figwidth()
    except Exception:  # pragma: no cover - unusual Axes
        width_in = 6.0
    chars = max(int(width_in * 72 / (0.55 * fontsize)), 20)
    return "\n".join(textwrap.fill(line, chars, break_on_hyphens=False)
                     for line in text.split("\n"))


def _suptitle(fig: Any, title: str, *, fontsize: float = 11.0) -> None:
    """A figure title wrapped to the figure's width."""
    import textwrap

    chars = max(int(fig.get_figwidth() * 0.92 * 72 / (0.55 * fontsize)), 20)
    fig.suptitle("\n".join(textwrap.fill(line, chars, break_on_hyphens=False)
                           for line in title.split("\n")), fontsize=fontsize)


def _set_title(ax: Any, title: str, *, fontsize: float = 10.0) -> None:
    ax.set_title(_wrap(title, ax, fontsize=fontsize), fontsize=fontsize)


def _reduced_title(original: Ellipsoid, e: Ellipsoid) -> str:
    """``velocity ellipsoid`` or, when reduced, which operation made it from which."""
    if original.dim == e.dim:
        return f"{e.kind} ellipsoid"
    how = "section" if e.kind == "force" else "projection"
    comps = ", ".join(e.labels or ())
    return f"{how} of the {original.dim}-D {e.kind} ellipsoid onto {comps}"


def _fmt_len(x: float) -> str:
    return "∞" if np.isinf(x) else f"{x:.3g}"


def _reduce(e: Ellipsoid, components: Sequence[int] | Sequence[str] | None, dim: int) -> Ellipsoid:
    """``e`` restricted to ``dim`` components: velocities are projected (the velocity
    of those components alone), forces sectioned (forces with only those components)."""
    if components is None:
        if e.dim == dim:
            return e
        want = ("vx", "vy") if dim == 2 else ("vx", "vy", "vz")
        if e.labels is None or not all(w in e.labels for w in want):
            raise InputError(f"a {e.dim}-component ellipsoid needs components=... naming the {dim} "
                             f"to draw; its labels are {e.labels}")
        components = list(want)
    if len(components) != dim:
        raise InputError(f"components must name {dim} components; got {list(components)}")
    return e.section(components) if e.kind == "force" else e.project(components)


def _auto_scale(e: Ellipsoid | None, size: float, fraction: float) -> float:
    if e is None:
        return 1.0
    finite = e.lengths[np.isfinite(e.lengths) & (e.lengths > 0)]
    if finite.size == 0:
        return 1.0
    return float(fraction * size / finite.max())


def _nice(x: float) -> float:
    """``x`` rounded down to 1, 2 or 5 times a power of ten (a readable scale)."""
    if not np.isfinite(x) or x <= 0:
        return 1.0
    p = 10.0 ** np.floor(np.log10(x))
    for m in (5.0, 2.0, 1.0):
        if m * p <= x * (1 + 1e-12):
            return float(m * p)
    return float(p)  # pragma: no cover


def _double_arrow(ax: Any, a: FloatArray, b: FloatArray, color: str, lw: float) -> None:
    for tip, tail in ((b, a), (a, b)):
        d = tip - tail
        ax.annotate("", xy=tuple(tip), xytext=tuple(tip - 0.08 * d),
                    arrowprops={"arrowstyle": "-|>", "color": color, "lw": lw,
                                "mutation_scale": 14, "shrinkA": 0, "shrinkB": 0})


def draw_ellipse(
    ellipsoid: Ellipsoid,
    *,
    center: ArrayLike = (0.0, 0.0),
    scale: float = 1.0,
    components: Sequence[int] | Sequence[str] | None = None,
    ax: Any = None,
    color: str | None = None,
    linestyle: str = "-",
    label: str | None = None,
    inf_length: float | None = None,
    fill: bool = True,
    num: int = 181,
) -> Any:
    """Draw a 2-D ellipse, or its degenerate or unbounded form.

    Parameters
    ----------
    ellipsoid : Ellipsoid
        Two components, or more with ``components`` naming two (default
        ``("vx", "vy")`` when labelled so): a velocity ellipsoid is projected, a
        force ellipsoid sectioned.
    center : array_like, shape (2,)
        Where to draw it (e.g. the task point).
    scale : float
        Drawing scale: a semi-axis of length ``L`` is drawn ``scale · L`` long.
    ax : matplotlib Axes, optional
    color, linestyle, label : matplotlib styling; ``label`` goes to the legend.
    inf_length : float, optional
        Drawn half-length of an infinite axis (default twice the largest drawn
        finite semi-axis, or 1).
    fill : bool
        Shade the inside lightly.
    num : int
        Points on the curve.

    Returns
    -------
    matplotlib Axes
    """
    ax = _axes(ax)
    e = _reduce(ellipsoid, components, 2)
    if e.batch_shape:
        raise InputError(f"draw_ellipse draws one ellipse; got a batch of shape {e.batch_shape}")
    if not (np.isfinite(scale) and scale > 0):
        raise InputError(f"scale must be a positive finite number; got {scale}")
    c = np.asarray(center, dtype=float).reshape(2)
    color = color or (FORCE_COLOR if e.kind == "force" else VELOCITY_COLOR)
    axes = np.asarray(e.axes, dtype=float)
    lengths = np.asarray(e.lengths, dtype=float)
    a0, a1 = axes[:, 0], axes[:, 1]
    l0, l1 = lengths
    drawn = scale * lengths[np.isfinite(lengths)]
    big = float(drawn.max()) if drawn.size and drawn.max() > 0 else 0.0
    r_inf = float(inf_length) if inf_length is not None else (2.0 * big if big > 0 else 1.0)
    lw = 1.8
    if np.isinf(l0):  # unstable direction(s): open lines with arrowheads
        if np.isinf(l1):
            for a in (a0, a1):
                p, q = c - r_inf * a, c + r_inf * a
                ax.plot([p[0], q[0]], [p[1], q[1]], color=color, ls=linestyle, lw=lw, zorder=4)
                _double_arrow(ax, p, q, color, lw)
            ax.plot([], [], color=color, ls=linestyle, lw=lw, label=label, zorder=4)
        else:
            w = scale * l1
            offsets = (0.0,) if w == 0.0 else (-w, w)
            for k, off in enumerate(offsets):
                p, q = c + off * a1 - r_inf * a0, c + off * a1 + r_inf * a0
                ax.plot([p[0], q[0]], [p[1], q[1]], color=color, ls=linestyle, lw=lw,
                        label=label if k == 0 else None, zorder=4)
                _double_arrow(ax, p, q, color, lw)
            if w > 0 and fill:
                band = np.array([c - w * a1 - r_inf * a0, c - w * a1 + r_inf * a0,
                                 c + w * a1 + r_inf * a0, c + w * a1 - r_inf * a0])
                ax.fill(band[:, 0], band[:, 1], color=color, alpha=0.08, lw=0)
        tip = c + 1.13 * r_inf * a0
        ax.text(tip[0], tip[1], "∞", color=color, fontsize=14, ha="center", va="center")
        ax.update_datalim([tip, c - 1.13 * r_inf * a0])  # keep the mark inside the view
        return ax
    if l0 == 0.0:  # cannot move at all: a point
        ax.plot([c[0]], [c[1]], marker="o", ms=7, mfc="none", mec=color, ls="none", label=label)
        return ax
    if l1 == 0.0:  # degenerate: a segment with end ticks
        p, q = c - scale * l0 * a0, c + scale * l0 * a0
        ax.plot([p[0], q[0]], [p[1], q[1]], color=color, ls=linestyle, lw=2.4, label=label,
                solid_capstyle="butt", zorder=4)
        tick = 0.12 * scale * l0 * a1
        for end in (p, q):
            ax.plot([end[0] - tick[0], end[0] + tick[0]], [end[1] - tick[1], end[1] + tick[1]],
                    color=color, lw=2.0, zorder=4)
        return ax
    t = np.linspace(0.0, 2.0 * np.pi, num)
    pts = c + scale * (np.cos(t)[:, None] * (l0 * a0) + np.sin(t)[:, None] * (l1 * a1))
    ax.plot(pts[:, 0], pts[:, 1], color=color, ls=linestyle, lw=lw, label=label, zorder=4)
    if fill:
        ax.fill(pts[:, 0], pts[:, 1], color=color, alpha=0.08, lw=0)
    return ax


def _finish_2d(ax: Any, title: str | None, xlabel: str = "x", ylabel: str = "y") -> None:
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, lw=0.4, alpha=0.5)
    if title:
        _set_title(ax, title)
    _legend_below(ax)


def _legend_below(ax: Any) -> None:
    """Legend under the plot, where it cannot hide the mechanism."""
    handles, _ = ax.get_legend_handles_labels()
    if handles:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, 0.0), borderaxespad=4.2, fontsize=8,
                  framealpha=0.9, ncol=1)


def _kinds_title(kinds: Sequence[str]) -> str:
    return ", ".join(k.replace("_", "-") for k in kinds) if kinds else ""


def _findings_title(res: Any) -> str:
    """``singular: unstable; structure: hyperstatic`` (structure and singularities
    apart, see :func:`manipulability.report.split_findings`)."""
    from .report import split_findings

    structure, singular = split_findings(res)
    parts = []
    if singular:
        parts.append("singular: " + _kinds_title(sorted({f.kind.value for f in singular})))
    if structure:
        parts.append("structure: " + _kinds_title(sorted({f.kind.value for f in structure})))
    return "; ".join(parts) or "no singularity"


def plot_planar_mechanism(
    *,
    links: Sequence[ArrayLike],
    task_point: ArrayLike,
    velocity: Ellipsoid | None = None,
    force: Ellipsoid | None = None,
    joints: ArrayLike | None = None,
    ground: ArrayLike | None = None,
    bodies: Sequence[ArrayLike] = (),
    prismatic: Sequence[ArrayLike] = (),
    velocity_scale: float | None = None,
    force_scale: float | None = None,
    ax: Any = None,
    title: str | None = None,
) -> Any:
    """A planar mechanism with its velocity and force ellipses at the task point.

    Parameters
    ----------
    links : sequence of array_like, each shape (k, 2)
        Polylines of the links (world coordinates).
    task_point : array_like, shape (2,)
    velocity, force : Ellipsoid, optional
        Ellipses to draw at the task point (see :func:`draw_ellipse`).
    joints : array_like, shape (j, 2), optional
        Revolute joints (drawn as small circles).
    ground : array_like, shape (g, 2), optional
        Joints fixed to the ground (drawn with a ground mark).
    bodies : sequence of array_like, each shape (k, 2)
        Closed outlines of rigid bodies (platform, object), shaded.
    prismatic : sequence of array_like, each shape (2, 2)
        Segments of active prismatic joints, drawn as a thick sleeve.
    velocity_scale, force_scale : float, optional
        Drawing scales; default: the largest finite semi-axis is drawn at 35 % of
        the mechanism's size, rounded to 1, 2 or 5 × 10^k (stated in the legend).
    ax : matplotlib Axes, optional
    title : str, optional

    Returns
    -------
    matplotlib Axes
    """
    ax = _axes(ax)
    polys = [np.asarray(p, dtype=float).reshape(-1, 2) for p in links]
    body_polys = [np.asarray(b, dtype=float).reshape(-1, 2) for b in bodies]
    t = np.asarray(task_point, dtype=float).reshape(2)
    pts = np.vstack([*polys, *body_polys, t[None, :]])
    size = float(np.max(np.ptp(pts, axis=0))) or 1.0
    for b in body_polys:
        ax.fill(b[:, 0], b[:, 1], color=_BODY_COLOR, ec="0.35", lw=1.2, zorder=1)
    for p in polys:
        ax.plot(p[:, 0], p[:, 1], color=_LINK_COLOR, lw=2.0, zorder=2, solid_capstyle="round")
    for seg in prismatic:
        s = np.asarray(seg, dtype=float).reshape(2, 2)
        mid = s.mean(axis=0)
        half = 0.2 * (s[1] - s[0])
        ax.plot([mid[0] - half[0], mid[0] + half[0]], [mid[1] - half[1], mid[1] + half[1]],
                color="0.45", lw=6.0, zorder=2.5, solid_capstyle="butt")
    if ground is not None:
        g = np.asarray(ground, dtype=float).reshape(-1, 2)
        ax.plot(g[:, 0], g[:, 1], ls="none", marker="^", ms=11, mfc="0.6", mec="0.2", zorder=2.6)
    if joints is not None:
        j = np.asarray(joints, dtype=float).reshape(-1, 2)
        ax.plot(j[:, 0], j[:, 1], ls="none", marker="o", ms=6, mfc="white", mec=_LINK_COLOR,
                mew=1.4, zorder=3)
    ax.plot([t[0]], [t[1]], ls="none", marker="+", ms=12, mew=2, color="k", zorder=5,
            label="task point")
    r_inf = 0.6 * size
    for e, user_scale, style, name in ((velocity, velocity_scale, "-", "velocity"),
                                       (force, force_scale, "--", "force")):
        if e is None:
            continue
        e2 = _reduce(e, None, 2)
        sc = float(user_scale) if user_scale is not None else _nice(_auto_scale(e2, size, 0.35))
        notes = []
        if np.any(np.isinf(e2.lengths)):
            notes.append("∞ axis")
        if np.any(e2.lengths == 0.0):
            notes.append("zero axis")
        lens = ", ".join(_fmt_len(float(x)) for x in e2.lengths)
        label = f"{name} ellipse, semi-axes {lens}" + (f" ({'; '.join(notes)})" if notes else "")
        label += f", drawn ×{sc:g}"
        draw_ellipse(e2, center=t, scale=sc, ax=ax, linestyle=style, label=label,
                     inf_length=r_inf, color=FORCE_COLOR if name == "force" else VELOCITY_COLOR)
    _finish_2d(ax, title, *_WORLD_LABELS[:2])
    return ax


def plot_3rpr(
    config: Any,
    *,
    model: str = "physical",
    force: bool = True,
    ax: Any = None,
    title: str | None = None,
    velocity_scale: float | None = None,
    force_scale: float | None = None,
) -> Any:
    """A planar 3-RPR configuration with its ellipses at the task point (Figs. 6–8).

    Parameters
    ----------
    config : manipulability.mechanisms.planar_platform.PlanarConfiguration
    model : {"physical", "as_printed"}
        Which Jacobians to analyse (see :mod:`~manipulability.mechanisms.planar_platform`).
    force : bool
        Also draw the force ellipse (dashed).
    ax, title, velocity_scale, force_scale : see :func:`plot_planar_mechanism`.

    Returns
    -------
    matplotlib Axes
    """
    mech = config.mechanism
    legs = mech.inverse_kinematics(config.position, config.angle)
    jac = config.jacobians(model=model)
    res = jac.analyze()
    base = np.asarray(mech.base_points)
    tips = np.asarray(legs.tips)
    links = [np.stack([base[i], tips[i]]) for i in range(3)]
    if title is None:
        title = f"{config.name}: " + (_findings_title(res).replace("no singularity",
                                                                   "stable, non-singular"))
    return plot_planar_mechanism(
        links=links, task_point=np.asarray(jac.extras["task_point"]), velocity=res.velocity_ellipsoid,
        force=res.force_ellipsoid if force else None, joints=np.vstack([base, tips]),
        ground=base, bodies=[tips], prismatic=links, ax=ax, title=title,
        velocity_scale=velocity_scale, force_scale=force_scale,
    )


def plot_planar_grasp(
    grasp: Any,
    *,
    object_outline: ArrayLike | None = None,
    force: bool = True,
    ax: Any = None,
    title: str | None = None,
    velocity_scale: float | None = None,
    force_scale: float | None = None,
) -> Any:
    """A planar grasp with the ellipses of its task point (Fig. 5).

    Parameters
    ----------
    grasp : manipulability.mechanisms.grasp.Grasp
        Planar, with fingers built by ``Finger.from_chain`` on a
        :class:`~manipulability.chains.PlanarChain` (their links are drawn).
    object_outline : array_like, shape (k, 2), optional
        The held object's outline; default a bar through the contacts, extended
        beyond them by a quarter of their distance.
    force, ax, title, velocity_scale, force_scale : see :func:`plot_3rpr`.

    Returns
    -------
    matplotlib Axes
    """
    if not grasp.planar:
        raise InputError("plot_planar_grasp draws planar grasps; this grasp is spatial")
    links, joints, ground = [], [], []
    for f in grasp.fingers:
        if f.chain is None or not hasattr(f.chain, "joint_positions"):
            continue
        p = np.asarray(f.chain.joint_positions(f.q), dtype=float)
        links.append(p)
        joints.append(p[:-1])
        ground.append(p[0])
    contacts = np.array([np.asarray(c.point, dtype=float) for c in grasp.contacts])
    if object_outline is None:
        if len(contacts) >= 2:
            a, b = contacts[0], contacts[-1]
            d = b - a
            n = np.array([-d[1], d[0]]) / max(float(np.linalg.norm(d)), 1e-300)
            normal = grasp.contacts[0].normal
            if normal is not None and float(np.dot(n, np.asarray(normal))) < 0:
                n = -n
            th = 0.06 * float(np.linalg.norm(d)) * 2
            a0, b0 = a - 0.25 * d, b + 0.25 * d
            outline = np.array([a0, b0, b0 + th * n, a0 + th * n])
        else:
            outline = contacts[0] + 0.1 * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]])
    else:
        outline = np.asarray(object_outline, dtype=float).reshape(-1, 2)
    res = grasp.analyze()
    if title is None:
        title = "planar grasp: " + _findings_title(res)
    ax = plot_planar_mechanism(
        links=links, task_point=grasp.task_point, velocity=res.velocity_ellipsoid,
        force=res.force_ellipsoid if force else None,
        joints=np.vstack(joints) if joints else None,
        ground=np.vstack(ground) if ground else None, bodies=[outline], ax=ax, title=title,
        velocity_scale=velocity_scale, force_scale=force_scale,
    )
    ax.plot(contacts[:, 0], contacts[:, 1], ls="none", marker="o", ms=5, color="k", zorder=4,
            label="contacts")
    _legend_below(ax)
    return ax


def _drawn_3d(ax: Any) -> FloatArray:
    """Corners of what a 3-D Axes already shows (empty when nothing is drawn)."""
    if not (ax.lines or ax.collections):
        return np.zeros((0, 3))
    lims = [ax.get_xlim(), ax.get_ylim(), ax.get_zlim()]
    return np.array([[x, y, z] for x in lims[0] for y in lims[1] for z in lims[2]])


def _set_equal_3d(ax: Any, pts: FloatArray, before: FloatArray | None = None) -> None:
    """Equal-aspect limits around ``pts`` and what was drawn ``before``."""
    if before is not None and len(before):
        pts = np.vstack([pts, before])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    mid, half = (lo + hi) / 2, max(float(np.max(hi - lo)) / 2, 1e-9) * 1.05
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.locator_params(nbins=5)


def _draw_ellipsoid_3d(ax: Any, e: Ellipsoid, c: FloatArray, scale: float, surface: bool,
                       r_inf: float, labels: bool) -> FloatArray:
    """Draw on a 3-D Axes; return the points drawn (for limits)."""
    axes = np.asarray(e.axes, dtype=float)
    lengths = np.asarray(e.lengths, dtype=float)
    finite = np.isfinite(lengths)
    drawn: list[FloatArray] = [c[None, :]]
    if surface and finite.all():
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 41), np.linspace(0, np.pi, 21))
        sph = np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)], -1)
        pts = c + scale * np.einsum("ij,...j->...i", axes * lengths, sph)
        ax.plot_surface(pts[..., 0], pts[..., 1], pts[..., 2], color="0.6", alpha=0.18,
                        linewidth=0, shade=True)
        ax.plot_wireframe(pts[..., 0], pts[..., 1], pts[..., 2], color="0.45", lw=0.25,
                          rstride=2, cstride=4, alpha=0.5)
        drawn.append(pts.reshape(-1, 3))
    for k, (i, j) in enumerate(((0, 1), (0, 2), (1, 2))):
        if finite[i] and finite[j]:
            ring = c + scale * e.principal_ellipse(i, j, num=121)
            ax.plot(ring[:, 0], ring[:, 1], ring[:, 2], color=_PLANE_COLORS[k], lw=1.6,
                    label=f"principal plane ({i + 1},{j + 1})" if labels else None)
            drawn.append(ring)
    for i in range(3):
        a = axes[:, i]
        if finite[i]:
            p, q = c - scale * lengths[i] * a, c + scale * lengths[i] * a
            ax.plot(*np.stack([p, q]).T, color="k", lw=1.0, ls=":")
            if labels:
                ax.text(*(q + 0.04 * scale * max(lengths[finite].max(), 1e-12) * a),
                        f"{lengths[i]:.3g}", fontsize=8)
        else:
            p, q = c - r_inf * a, c + r_inf * a
            ax.plot(*np.stack([p, q]).T, color="tab:red", lw=2.0,
                    label="infinite axis (unstable)" if labels else None)
            for end, d in ((q, a), (p, -a)):
                ax.quiver(*end, *(0.15 * r_inf * d), color="tab:red", lw=2.0)
            ax.text(*(q + 0.2 * r_inf * a), "∞", color="tab:red", fontsize=14)
            drawn.append(np.stack([p, q]))
    return np.vstack(drawn)


def plot_ellipsoid_3d(
    ellipsoid: Ellipsoid,
    *,
    center: ArrayLike | None = None,
    scale: float = 1.0,
    components: Sequence[int] | Sequence[str] | None = None,
    surface: bool = True,
    ax: Any = None,
    title: str | None = None,
    axis_labels: Sequence[str] | None = None,
) -> Any:
    """A spatial ellipsoid with its three principal-plane ellipses (Figs. 9–11).

    Parameters
    ----------
    ellipsoid : Ellipsoid
        Three components, or more with ``components`` naming three (default
        ``("vx", "vy", "vz")`` when labelled so).
    center : array_like, shape (3,), optional
        Where to draw it, in world coordinates (e.g. the task point on a drawing of
        the mechanism): the axes are then labelled as world coordinates. Default:
        the origin of the component axes (labelled ``vx (task twist)``, …).
    scale : float
        Drawing scale: a semi-axis of length ``L`` is drawn ``scale · L`` long.
    surface : bool
        Draw the translucent surface (only when every axis is finite).
    ax : 3-D matplotlib Axes, optional
        Draw over what it already shows: the limits grow to include both.
    title : str, optional
        Default: the kind, the semi-axes, and "projection … onto vx, vy, vz" when the
        ellipsoid has more than three components.
    axis_labels : sequence of 3 str, optional
        Default: the component labels with what they are, or world coordinates when
        ``center`` is given.

    Returns
    -------
    matplotlib Axes (3-D)
    """
    ax = _axes(ax, "3d")
    before = _drawn_3d(ax)
    e = _reduce(ellipsoid, components, 3)
    c = np.zeros(3) if center is None else np.asarray(center, dtype=float).reshape(3)
    lengths = np.asarray(e.lengths)
    fin = lengths[np.isfinite(lengths)]
    r_inf = 2.0 * scale * float(fin.max()) if fin.size and fin.max() > 0 else 1.0
    pts = _draw_ellipsoid_3d(ax, e, c, scale, surface, r_inf, labels=True)
    _set_equal_3d(ax, pts, before)
    if axis_labels is not None:
        names = tuple(axis_labels)
    else:
        names = _WORLD_LABELS if center is not None else _component_labels(e)
    _label_3d(ax, names)
    lens = ", ".join(_fmt_len(float(x)) for x in lengths)
    scaled = f", drawn ×{scale:g}" if scale != 1.0 else ""
    _set_title(ax, title or f"{_reduced_title(ellipsoid, e)}, semi-axes {{{lens}}}{scaled}")
    ax.legend(loc="upper left", fontsize=7)
    return ax


def _label_3d(ax: Any, names: Sequence[str]) -> None:
    """Axis labels of a 3-D Axes, padded off the tick labels."""
    ax.set_xlabel(names[0], labelpad=2)
    ax.set_ylabel(names[1], labelpad=2)
    ax.set_zlabel(names[2], labelpad=2)
    ax.set_box_aspect((1, 1, 1), zoom=0.86)


def plot_principal_ellipses(
    ellipsoid: Ellipsoid,
    *,
    components: Sequence[int] | Sequence[str] | None = None,
    reference_lengths: Sequence[float] | None = None,
    reference_label: str = "reference",
    ax: Any = None,
    title: str | None = None,
) -> Any:
    """The three principal-plane ellipses of a 3-D ellipsoid, drawn flat.

    Each ellipse is drawn in its own principal coordinates (horizontal: the
    longer axis), so the true shapes and lengths can be read off; an infinite
    axis appears as an open band (see :func:`draw_ellipse`).

    Parameters
    ----------
    ellipsoid : Ellipsoid
    components : see :func:`plot_ellipsoid_3d`
    reference_lengths : sequence of 3 float, optional
        Semi-axes to draw beside ours, dashed grey (e.g. the paper's printed ones).
    reference_label : str
        Legend text for them.
    ax, title : see :func:`plot_ellipsoid_3d`

    Returns
    -------
    matplotlib Axes
    """
    ax = _axes(ax)
    e = _reduce(ellipsoid, components, 3)
    lengths = np.asarray(e.lengths, dtype=float)
    fin = lengths[np.isfinite(lengths)]
    ref = None if reference_lengths is None else np.asarray(reference_lengths, dtype=float)
    if ref is not None and ref.shape != (3,):
        raise InputError(f"reference_lengths must have 3 entries; got shape {ref.shape}")
    big = float(fin.max()) if fin.size and fin.max() > 0 else 1.0
    if ref is not None:
        big = max(big, float(ref[np.isfinite(ref)].max(initial=0.0)))
    step = 2.3 * big
    for k, (i, j) in enumerate(((0, 1), (0, 2), (1, 2))):
        plane = Ellipsoid(np.eye(2), np.array([lengths[i], lengths[j]]), kind=e.kind)
        draw_ellipse(plane, center=(k * step, 0.0), ax=ax, color=_PLANE_COLORS[k],
                     label=f"axes {i + 1},{j + 1}: {_fmt_len(lengths[i])} × {_fmt_len(lengths[j])}",
                     inf_length=1.1 * big)
        if ref is not None:
            draw_ellipse(Ellipsoid(np.eye(2), np.array([ref[i], ref[j]])), center=(k * step, 0.0),
                         ax=ax, color="0.45", linestyle="--", fill=False,
                         label=reference_label if k == 0 else None, inf_length=1.1 * big)
    vert = [float(lengths[1])] + ([float(ref[1])] if ref is not None else [])
    v = max((x for x in vert if np.isfinite(x)), default=big) or big
    ax.set_ylim(-1.35 * v, 1.35 * v)
    ax.set_xticks([k * step for k in range(3)], ["plane (1,2)", "plane (1,3)", "plane (2,3)"])
    what = "task twist" if e.kind == "velocity" else ("task wrench" if e.kind == "force" else e.kind)
    _finish_2d(ax, title or "principal-plane ellipses", xlabel=f"principal planes ({what})",
               ylabel="semi-axis length")
    ax.set_aspect("equal", adjustable="box")
    return ax


def plot_stewart(
    platform: Any,
    position: ArrayLike,
    rotation: ArrayLike,
    *,
    ellipsoid: Ellipsoid | None = None,
    task_point: ArrayLike | None = None,
    scale: float | None = None,
    ax: Any = None,
    title: str | None = None,
) -> Any:
    """A Gough–Stewart platform at a pose, with an ellipsoid at its task point.

    Parameters
    ----------
    platform : manipulability.mechanisms.stewart.GoughStewart
    position : array_like, shape (3,)
        World position of the platform frame's origin.
    rotation : array_like, shape (3, 3)
    ellipsoid : Ellipsoid, optional
        Translational velocity ellipsoid to draw at the task point (default: the
        one of ``platform.constrained_jacobians(position, rotation)``).
    task_point : array_like, shape (3,), optional
        World point to draw it at (default ``position``).
    scale : float, optional
        Drawing scale of the ellipsoid (default 0.5; the legend says so).

    Returns
    -------
    matplotlib Axes (3-D)
    """
    ax = _axes(ax, "3d")
    legs = platform.inverse_kinematics(position, rotation)
    base = np.asarray(platform.base_anchors, dtype=float)
    tips = np.asarray(legs.platform_points, dtype=float)
    if ellipsoid is None:
        ellipsoid = platform.constrained_jacobians(position, rotation).analyze().velocity_ellipsoid
    c = np.asarray(position if task_point is None else task_point, dtype=float).reshape(3)
    for i in range(6):
        ax.plot(*np.stack([base[i], tips[i]]).T, color=_LINK_COLOR, lw=2.0)
    for pts, col in ((base, "0.55"), (tips, "0.35")):
        uniq = np.unique(np.round(pts, 12), axis=0)
        if len(uniq) >= 3:
            centre = uniq.mean(axis=0)
            ang = np.arctan2(uniq[:, 1] - centre[1], uniq[:, 0] - centre[0])
            ring = uniq[np.argsort(ang)]
            ring = np.vstack([ring, ring[:1]])
            ax.plot(*ring.T, color=col, lw=2.5)
    ax.scatter(*base.T, color="0.3", s=25, depthshade=False)
    ax.scatter(*tips.T, color="0.1", s=25, depthshade=False)
    s = 0.5 if scale is None else float(scale)
    e = _reduce(ellipsoid, None, 3)
    fin = np.asarray(e.lengths)[np.isfinite(e.lengths)]
    r_inf = 2.0 * s * float(fin.max()) if fin.size and fin.max() > 0 else 1.0
    pts = _draw_ellipsoid_3d(ax, e, c, s, True, r_inf, labels=False)
    ax.plot([], [], color="0.5", lw=6, alpha=0.4,
            label=f"velocity ellipsoid at the task point, drawn ×{s:g}")
    _set_equal_3d(ax, np.vstack([base, tips, pts]))
    _label_3d(ax, _WORLD_LABELS)
    _set_title(ax, title or "Gough–Stewart platform")
    ax.legend(loc="upper left", fontsize=7)
    return ax


def _same(a: Any, b: Any) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and bool(np.allclose(a, b, rtol=1e-12, atol=1e-12))


def _model_geometry(problem: Any) -> tuple[str, Any] | None:
    """The drawable mechanism behind a built-in model, when we know it and it matches the
    model's Jacobians exactly (otherwise ``None``: only the ellipses are drawn)."""
    name = problem.name
    if name.startswith("3rpr-"):
        from .mechanisms import planar_platform as pp

        makers = {"3rpr-fig6": lambda: pp.fig6_configurations()[0],
                  "3rpr-fig7": pp.fig7_configuration,
                  "3rpr-fig8": lambda: pp.fig8_configurations([0.05])[0]}
        if name in makers:
            conf = makers[name]()
            if _same(conf.jacobians().J_T, problem.J_T) and _same(conf.jacobians().J_C, problem.J_C):
                return "3rpr", conf
    if name.startswith("gough-stewart-paper-case"):
        from .mechanisms.stewart import paper_stewart_cases

        try:
            case = paper_stewart_cases()[int(name.rsplit("case", 1)[1]) - 1]
        except (ValueError, IndexError):
            return None
        if _same(case.J_T, problem.J_T) and _same(case.J_C, problem.J_C):
            return "stewart", case
    return None


def mechanism_drawing(mechanism: Any, q: ArrayLike) -> dict[str, Any]:
    """What :func:`plot_planar_mechanism` needs to draw a
    :class:`manipulability.multibody.Mechanism` at joint coordinates ``q``: each
    body as a line (two attachment points) or a shaded polygon (three or more)
    through the world points where its joints and loop closures attach; joints
    as circles, contacts (``mechanism.contacts``) as dots, attachments to ``ground``
    as ground marks; floating and planar joints (free bodies) are not drawn; the task
    point, which is also a corner of its body's outline (a coupler body is drawn as
    the polygon through its joints and its coupler point, not as a line that leaves
    the point floating)."""
    poses = mechanism.forward(q)
    attach: dict[str, list[FloatArray]] = {}
    joints: list[FloatArray] = []
    ground: list[FloatArray] = []
    contacts: list[FloatArray] = []
    for j in (*mechanism.joints, *mechanism.loops, *getattr(mechanism, "contacts", ())):
        if getattr(j, "type", "") in ("floating", "planar"):   # a free body: nothing to draw
            continue
        point = (np.asarray(poses[j.parent]) @ np.asarray(j.origin))[:3, 3]
        (contacts if hasattr(j, "model") else joints).append(point)
        for body in (j.parent, j.child):
            if body == "ground":
                ground.append(point)
            else:
                attach.setdefault(body, []).append(point)
    task = mechanism.task
    tp = (np.asarray(poses[task.body]) @ np.r_[np.asarray(task.point, dtype=float), 1.0])[:3]
    own = attach.get(task.body, [])
    if task.body != "ground" and own and all(float(np.linalg.norm(p - tp)) > 1e-9 for p in own):
        own.append(tp)
        a, b = own[0], own[1]
        if len(own) == 3 and float(np.linalg.norm(np.cross(b - a, tp - a))) < 1e-12:
            line = sorted(own, key=lambda p: float(np.dot(p - a, b - a)))  # collinear: a line
            attach[task.body] = [line[0], line[-1]]
    links = [np.asarray(pts) for pts in attach.values() if len(pts) == 2]
    polys = [np.asarray(pts) for pts in attach.values() if len(pts) > 2]
    return {"links": links, "bodies": polys, "joints": np.asarray(joints).reshape(-1, 3),
            "contacts": np.asarray(contacts).reshape(-1, 3),
            "ground": np.asarray(ground).reshape(-1, 3), "task_point": tp}


def _ring(pts: FloatArray) -> FloatArray:
    """The points of a body ordered around their centroid in their best-fit plane
    (closed)."""
    c = pts.mean(axis=0)
    _, _, vt = np.linalg.svd(pts - c)
    u, v = (pts - c) @ vt[0], (pts - c) @ vt[1]
    ring = pts[np.argsort(np.arctan2(v, u))]
    return np.vstack([ring, ring[:1]])


def plot_mechanism_3d(
    drawing: dict[str, Any],
    *,
    ellipsoid: Ellipsoid | None = None,
    scale: float | None = None,
    ax: Any = None,
    title: str | None = None,
) -> Any:
    """A spatial mechanism in 3-D (world coordinates) with an ellipsoid at its task
    point: the Delta robot, the quadruped, two arms holding a box.

    Parameters
    ----------
    drawing : dict
        :func:`mechanism_drawing` of the mechanism.
    ellipsoid : Ellipsoid, optional
        Three components, or more with ``vx, vy, vz`` among them (projected).
    scale : float, optional
        Drawing scale (default: the largest finite semi-axis at 30 % of the
        mechanism's size, rounded to 1, 2 or 5 × 10^k; the legend says so).
    ax : 3-D matplotlib Axes, optional
    title : str, optional

    Returns
    -------
    matplotlib Axes (3-D)
    """
    ax = _axes(ax, "3d")
    before = _drawn_3d(ax)
    links = [np.asarray(p, dtype=float).reshape(-1, 3) for p in drawing["links"]]
    bodies = [np.asarray(b, dtype=float).reshape(-1, 3) for b in drawing["bodies"]]
    tp = np.asarray(drawing["task_point"], dtype=float).reshape(3)
    pts = np.vstack([*links, *bodies, tp[None, :],
                     np.asarray(drawing["ground"], dtype=float).reshape(-1, 3)])
    size = float(np.max(np.ptp(pts, axis=0))) or 1.0
    for b in bodies:
        ring = _ring(b)
        ax.plot(*ring.T, color="0.35", lw=1.6)
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        ax.add_collection3d(Poly3DCollection([ring[:-1]], color=_BODY_COLOR, alpha=0.45,
                                             edgecolor="none"))
    for p in links:
        ax.plot(*p.T, color=_LINK_COLOR, lw=2.0)
    j = np.asarray(drawing["joints"], dtype=float).reshape(-1, 3)
    if len(j):
        ax.scatter(*j.T, s=22, facecolor="white", edgecolor=_LINK_COLOR, depthshade=False,
                   label="joints")
    g = np.asarray(drawing["ground"], dtype=float).reshape(-1, 3)
    if len(g):
        ax.scatter(*g.T, s=50, marker="^", color="0.5", edgecolor="0.2", depthshade=False,
                   label="ground")
    cts = np.asarray(drawing.get("contacts", np.zeros((0, 3))), dtype=float).reshape(-1, 3)
    if len(cts):
        ax.scatter(*cts.T, s=28, color="k", depthshade=False, label="contacts")
    ax.scatter(*tp, s=60, marker="+", color="k", depthshade=False, label="task point")
    drawn = [pts]
    if ellipsoid is not None:
        e = _reduce(ellipsoid, None, 3)
        sc = float(scale) if scale is not None else _nice(_auto_scale(e, size, 0.3))
        fin = np.asarray(e.lengths)[np.isfinite(e.lengths)]
        r_inf = 0.5 * size if not fin.size else max(2.0 * sc * float(fin.max()), 0.3 * size)
        drawn.append(_draw_ellipsoid_3d(ax, e, tp, sc, True, r_inf, labels=False))
        lens = ", ".join(_fmt_len(float(x)) for x in e.lengths)
        how = "" if ellipsoid.dim == 3 else (" (section)" if e.kind == "force" else " (projection)")
        ax.plot([], [], color="0.5", lw=6, alpha=0.4,
                label=f"{e.kind} ellipsoid{how} at the task point,\nsemi-axes {{{lens}}}, "
                      f"drawn ×{sc:g}")
    _set_equal_3d(ax, np.vstack(drawn), before)
    _label_3d(ax, _WORLD_LABELS)
    if title:
        _set_title(ax, title)
    ax.legend(loc="upper left", fontsize=7)
    return ax


def model_figure(problem: Any, *, analysis: Any = None,
                 drawing: dict[str, Any] | None = None) -> Any:
    """The figure of a built-in model (what ``manip plot MODEL`` saves).

    Planar tasks (``vx, vy``): the mechanism with its velocity and force ellipses
    when its geometry is known, else the two ellipses alone in velocity and force
    axes. Spatial translation tasks (``vx, vy, vz``): the 3-D ellipsoid with its
    principal-plane ellipses (and the platform, for the paper's Gough–Stewart
    cases).

    Parameters
    ----------
    problem : manipulability.system.System
    analysis : Analysis, optional
        ``problem.analyze()`` when already computed.
    drawing : dict, optional
        :func:`mechanism_drawing` of the mechanism behind the model (planar tasks):
        the mechanism is drawn with its ellipses at the task point.

    Returns
    -------
    matplotlib Figure (not managed by pyplot)

    Raises
    ------
    InputError
        A task that is neither planar (``vx, vy``) nor spatial translation (contains
        ``vx, vy, vz``).
    """
    _matplotlib()
    from matplotlib.figure import Figure

    res = analysis if analysis is not None else problem.analyze()
    labels = tuple(problem.task_labels)
    from .multibody import Mechanism

    if drawing is None and isinstance(getattr(problem, "mechanism", None), Mechanism):
        drawing = mechanism_drawing(problem.mechanism, problem.q)
    geo = _model_geometry(problem)
    title = f"{problem.name}: {_findings_title(res)}"
    if geo is not None and geo[0] == "3rpr":
        fig = Figure(figsize=(7.0, 7.4), layout="constrained")
        plot_3rpr(geo[1], ax=fig.add_subplot(1, 1, 1), title=title)
        return fig
    if geo is not None and geo[0] == "stewart":
        case = geo[1]
        fig = Figure(figsize=(12.0, 6.0), layout="constrained")
        e = res.velocity_ellipsoid
        plot_ellipsoid_3d(e, ax=fig.add_subplot(1, 2, 1, projection="3d"))
        plot_stewart(case.mechanism, case.extras["position"], case.extras["rotation"], ellipsoid=e,
                     ax=fig.add_subplot(1, 2, 2, projection="3d"), title="the platform")
        _suptitle(fig, title)
        return fig
    if drawing is not None and all(c in labels for c in ("vx", "vy")) and "vz" not in labels:
        fig = Figure(figsize=(7.0, 7.4), layout="constrained")
        xy = slice(0, 2)
        plot_planar_mechanism(
            links=[pts[:, xy] for pts in drawing["links"]],
            bodies=[pts[:, xy] for pts in drawing["bodies"]],
            task_point=drawing["task_point"][xy], velocity=res.velocity_ellipsoid,
            force=res.force_ellipsoid, joints=drawing["joints"][:, xy],
            ground=drawing["ground"][:, xy], ax=fig.add_subplot(1, 1, 1), title=title)
        cts = drawing.get("contacts", np.zeros((0, 3)))
        if len(cts):
            ax = fig.axes[0]
            ax.plot(cts[:, 0], cts[:, 1], ls="none", marker="o", ms=5, color="k", zorder=4,
                    label="contacts")
            _legend_below(ax)
        return fig
    if all(c in labels for c in ("vx", "vy", "vz")) and drawing is not None:
        fig = Figure(figsize=(12.0, 6.2), layout="constrained")
        plot_ellipsoid_3d(res.velocity_ellipsoid, ax=fig.add_subplot(1, 2, 1, projection="3d"))
        plot_mechanism_3d(drawing, ellipsoid=res.velocity_ellipsoid,
                          ax=fig.add_subplot(1, 2, 2, projection="3d"),
                          title="the mechanism (world coordinates)")
        _suptitle(fig, title)
        return fig
    if all(c in labels for c in ("vx", "vy", "vz")):
        fig = Figure(figsize=(6.4, 6.0), layout="constrained")
        ax = fig.add_subplot(1, 1, 1, projection="3d")
        plot_ellipsoid_3d(res.velocity_ellipsoid, ax=ax)
        _suptitle(fig, title)
        return fig
    if len(labels) == 2 or all(c in labels for c in ("vx", "vy")):
        fig = Figure(figsize=(11.0, 5.6), layout="constrained")
        for k, (e, name) in enumerate(((res.velocity_ellipsoid, "velocity"),
                                       (res.force_ellipsoid, "force"))):
            e2 = _reduce(e, None if len(labels) == 2 else ["vx", "vy"], 2)
            ax = fig.add_subplot(1, 2, k + 1)
            lens = ", ".join(_fmt_len(float(x)) for x in e2.lengths)
            draw_ellipse(e2, ax=ax, label=f"{name} ellipse, semi-axes {lens}")
            names = _component_labels(e2)
            _finish_2d(ax, f"{_reduced_title(e, e2).replace('ellipsoid', 'ellipse')} "
                           "(no drawing of this mechanism)", *names)
        _suptitle(fig, title)
        return fig
    raise InputError(f"cannot draw model {problem.name!r}: its task components {labels} are "
                     "neither planar (vx, vy) nor a spatial translation (vx, vy, vz)")
