"""``J_C``, ``J_T`` and the closure residual of a compiled mechanism, evaluated batch
last and chunk by chunk.

:meth:`CompiledMechanism.kinematics` and :meth:`~CompiledMechanism.closure` keep
the batch as the leading axis (``(B, 3, 3)`` rotations, ``(B, 6, n)`` motion
subspaces): every step is a stack of tiny matrix products. Here the same formulas
run with the batch as the *last* axis, on chunks of :data:`CHUNK` configurations:

* a rotation is a ``(3, 3, C)`` array, a position ``(3, C)``, the world motion
  subspace of the joint columns ``(6, n, C)``: each component is one contiguous
  vector, and a product of 3×3 rotations or of a rotation and vectors is one
  ``einsum`` over them (:func:`_mm`, :func:`_mv`, :func:`_mtv`), not ``C`` tiny
  matmuls; cross products are written out component by component;
* products with constants (joint origins, child origins, constant motion
  subspaces, the pose of a body fixed to the ground) are one BLAS product over the
  whole chunk, and a body whose pose is constant keeps a constant ``(3, 3)``
  rotation (the ground first of all), so that products with it are folded;
  revolute and universal rotations are Rodrigues' formula with the constant axis,
  its zero entries skipped (:func:`_exp_axis`);
* each loop and the task only visit the joint columns on their paths, as runs of
  consecutive columns of one sign (no gather); a loop's rows are
  ``W_ω·ω + W_v·(v − p_b × ω) = (W_ω − W_v × p_b)·ω + W_v·v``: one ``(6, r)``
  coefficient array per configuration (``W`` in world axes; ``W = [0 | I]`` in
  the cut-joint frame for a spherical cut joint, so ``W_v`` is ``Ra`` itself),
  applied to the runs' twists ``[ω; v]`` by one ``einsum``; a half of ``W`` that
  is zero (the rows of one kind of constraint) is skipped;
* where the builder's structural pattern of ``J_Cp`` (:func:`structural_pattern`)
  has a chain structure, :func:`block_jacobians` writes the rows straight into the
  block form (:class:`~manipulability.blocks.ChainBlocks`, the layout found once,
  :func:`block_layout`) and ``J_T`` batch last: no dense ``J_C`` at all;
* otherwise (:func:`jacobians`) the chunk's blocks reach the batch-first
  ``(B, k, n)`` / ``(B, m, n)`` outputs through a small buffer of :data:`FLUSH`
  configurations that stays in cache and keeps zeros where no block writes
  (:func:`_flush`): one contiguous copy per buffer instead of strided writes into
  memory.

The formulas are those of :mod:`.compiled` (the batch-first path stays the
reference and serves the assembly, ``residual``, ``forward`` and
``body_jacobian``); the values agree with it to rounding (a few ulps: summation
order, fused multiply-adds in BLAS), with the same structural zeros.

A contact's rows are the same coefficient form (``Rbᵀ`` on both halves, shifted
to ``fb``'s origin); its residual ``log(G(W)⁻¹ F_a⁻¹ F_b)`` and the body twist of
``G(W)`` in its own columns use the batched :func:`~manipulability.spatial.log_transform`
and :func:`~manipulability.spatial.right_jacobian` on the chunk, as the batch-first
path does. Planar mechanisms (their rows come from an SVD of each loop's planar
``W``) are not handled here (:func:`supports` is false); :meth:`Mechanism.jacobians`
uses the batch-first path for them, and for batches smaller than :data:`MIN_BATCH`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..blocks import BlockClass, ChainBlocks, touched_active
from ..spatial import exp_rotation_batch_last as _exp
from ..spatial import log_transform, right_jacobian
from ..structure import ChainStructure, detect_chains, index_run

if TYPE_CHECKING:
    from .compiled import CompiledMechanism

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

__all__ = ["CHUNK", "FLUSH", "MIN_BATCH", "block_jacobians", "block_layout", "jacobians",
           "structural_pattern", "supports"]

#: Configurations per chunk of the evaluation (measured on the Delta and the 6-6
#: Gough–Stewart: 1024 and 2048 about equal and best, 4096 slower as the temporaries
#: leave the cache, 512 and less slower from Python's cost per numpy call).
CHUNK = 2048
#: Configurations per write of a chunk's blocks into the batch-first outputs.
FLUSH = 256
#: Smallest batch :meth:`Mechanism.jacobians` evaluates here: below it the fixed cost
#: of this path's many small numpy calls exceeds the batch-first path's (measured:
#: the two cross between 10 and 100 configurations on the Delta and the 6-6
#: Gough–Stewart; one configuration takes about 1.3× as long here).
MIN_BATCH = 64

_Block = tuple[slice, slice, FloatArray]

_EYE = np.eye(3)
_SPHERICAL, _FIXED, _FLOATING = 5, 6, 7


def supports(cm: CompiledMechanism) -> bool:
    """Whether :func:`jacobians` handles ``cm`` (a spatial mechanism)."""
    return not cm.planar


# ------------------------------------------------------------------ small algebra
# A rotation is (3, 3) (constant) or (3, 3, C); a vector (3,) or (3, C) / (3, d, C).

def _mm(a: FloatArray, b: FloatArray) -> FloatArray:
    """``a @ b`` of rotations, each constant ``(3, 3)`` or batch-last ``(3, 3, C)``."""
    if a.ndim == 2 and b.ndim == 2:
        return a @ b
    if a.ndim == 2:  # out[i, j] = Σ_k a[i, k] b[k, j]: one BLAS product over the chunk
        return np.tensordot(a, b, axes=(1, 0))
    if b.ndim == 2:  # out[i, j] = Σ_k a[i, k] b[k, j] = (bᵀ @ a[i])[j]
        return np.matmul(b.T, a)
    return np.einsum("ikc,kjc->ijc", a, b)


def _mv(a: FloatArray, v: FloatArray) -> FloatArray:
    """``a @ v`` for a rotation ``a`` and vectors ``v`` of shape (3,) or (3, *tail)."""
    if a.ndim == 2:
        return np.tensordot(a, v, axes=(1, 0)) if v.ndim > 1 else a @ v
    if v.ndim == 1:  # a constant vector: Σ_k a[:, k] v[k]
        return np.matmul(v, a)
    return np.einsum("ikc,kc->ic" if v.ndim == 2 else "ikc,klc->ilc", a, v)


def _mtv(a: FloatArray, v: FloatArray) -> FloatArray:
    """``aᵀ @ v`` for a rotation ``a`` and vectors ``v`` (3, *tail)."""
    if a.ndim == 2:
        return np.tensordot(a.T, v, axes=(1, 0)) if v.ndim > 1 else a.T @ v
    if v.ndim == 1:
        return np.tensordot(v, a, axes=(0, 0))
    return np.einsum("kic,kc->ic" if v.ndim == 2 else "kic,klc->ilc", a, v)


def _exp_axis(axis: FloatArray, q: FloatArray) -> FloatArray:
    """``exp(skew(q axis))`` for one unit axis and angles ``q`` (C,): Rodrigues'
    ``I + sin q K + 2 sin²(q/2) K²`` with the constant ``K = skew(axis)``, its zero
    entries skipped (the coefficients of
    :func:`manipulability.spatial.exp_rotation` at ``φ = q axis``)."""
    k1 = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]],
                   [-axis[1], axis[0], 0.0]])
    k2 = k1 @ k1
    sn = np.sin(q)
    h = np.sin(0.5 * q)
    c2 = 2.0 * h * h
    out = np.empty((3, 3, q.shape[0]))
    for i in range(3):
        for j in range(3):
            o = out[i, j]
            a, b = k1[i, j], k2[i, j]
            if b != 0.0:
                np.multiply(c2, b, out=o)
                if a != 0.0:
                    o += a * sn
            elif a != 0.0:
                np.multiply(sn, a, out=o)
            else:
                o.fill(0.0)
            if i == j:
                o += 1.0
    return out


# ------------------------------------------------------------------------- plan
@dataclass(frozen=True, eq=False)
class _Plan:
    """Per loop and for the task: the joint columns on the path, as runs of
    consecutive columns of one sign ``(slice, sign)`` (the child's path counts
    positively, the parent's negatively; shared joints cancel and are absent)."""

    loops: tuple[tuple[tuple[slice, float], ...], ...]
    task: tuple[tuple[slice, float], ...]
    contacts: tuple[tuple[tuple[slice, float], ...], ...]


def _runs(mask: FloatArray) -> tuple[tuple[slice, float], ...]:
    runs: list[tuple[slice, float]] = []
    start = None
    for j in range(len(mask) + 1):
        sgn = float(mask[j]) if j < len(mask) else 0.0
        if start is not None and sgn != float(mask[start]):
            runs.append((slice(start, j), float(mask[start])))
            start = None
        if start is None and sgn != 0.0:
            start = j
    return tuple(runs)


def _plan_of(cm: CompiledMechanism) -> _Plan:
    """The plan of ``cm``, built once and kept on it (as :meth:`Mechanism.compile`
    keeps the compiled model: no global cache holding mechanisms alive)."""
    plan = cm.__dict__.get("_fast_plan")
    if plan is None:
        plan = _Plan(tuple(_runs(sg) for sg in cm.loop_sign),
                     _runs(cm.body_mask[cm.task_body]),
                     tuple(_runs(sg) for sg in cm.contact_sign))
        object.__setattr__(cm, "_fast_plan", plan)
    return plan


# ------------------------------------------------------------------ kinematics
def _kinematics(cm: CompiledMechanism, q: FloatArray
                ) -> tuple[list[FloatArray], list[FloatArray], FloatArray]:
    """Body rotations, positions and the world motion subspace ``(6, n, C)`` at a chunk
    ``q`` of shape ``(n, C)`` (see :meth:`CompiledMechanism.kinematics`)."""
    n, c = q.shape
    nbod = len(cm.body_names)
    rot: list[FloatArray] = [_EYE] * nbod
    pos: list[FloatArray] = [np.zeros(3)] * nbod
    s_world = np.empty((6, n, c))
    s_world[:, int(cm.contact_col[0]):] = 0.0   # contact coordinates move no joint
    for k in range(len(cm.joint_names)):
        par, child = int(cm.joint_parent[k]), int(cm.joint_child[k])
        org, ci = cm.joint_origin[k], cm.joint_child_origin_inv[k]
        plain_o, plain_c = cm._plain[k]
        r_j, p_j = rot[par], pos[par]
        if not plain_o:
            d = _mv(r_j, org[:3, 3])
            p_j = (p_j[:, None] if p_j.ndim < d.ndim else p_j) + d
            r_j = _mm(r_j, org[:3, :3])
        c0, dof = int(cm.joint_col[k]), int(cm.joint_dof[k])
        code = int(cm.joint_type[k])
        axis, axis2 = cm.joint_axis[k], cm.joint_axis2[k]
        qj = q[c0:c0 + dof]
        rm: FloatArray | None = None
        pm: FloatArray | None = None
        # world columns [ω; v] (linear part at the world origin) of this joint
        w: FloatArray | None = None
        v_loc: FloatArray | None = None      # r_j @ (linear part of S) where non-zero
        if code == _FIXED:
            pass
        elif code == _SPHERICAL:
            rm = _exp(qj)
            w = np.broadcast_to(r_j[:, :, None], (3, 3, c)) if r_j.ndim == 2 else r_j
        elif code == _FLOATING:
            rm = _exp(qj[:3])
            pm = qj[3:]
            w = np.broadcast_to(r_j[:, :, None], (3, 3, c)) if r_j.ndim == 2 else r_j
            # linear columns: ω columns give skew(p) (twist at the joint origin), v: I
            sk = np.zeros((3, 3, c))
            px, py, pz = pm
            sk[0, 1], sk[0, 2] = -pz, py
            sk[1, 0], sk[1, 2] = pz, -px
            sk[2, 0], sk[2, 1] = -py, px
            v_loc = np.concatenate([_mm(r_j, sk), np.broadcast_to(
                r_j[:, :, None], (3, 3, c)) if r_j.ndim == 2 else r_j], axis=1)
            w = np.concatenate([w, np.zeros((3, 3, c))], axis=1)
        elif code == 1:  # prismatic
            pm = axis[:, None] * qj[0]
            w = np.zeros((3, 1, c))
            v_loc = _col(_mv(r_j, axis), c)
        else:
            rm = _exp_axis(axis, qj[0])
            wa = _col(_mv(r_j, axis), c)
            if code == 0:  # revolute
                w = wa
            elif code == 2:  # cylindrical
                pm = axis[:, None] * qj[1]
                w = np.concatenate([wa, np.zeros((3, 1, c))], axis=1)
                v_loc = np.concatenate([np.zeros((3, 1, c)), wa], axis=1)
            elif code == 3:  # universal
                r2 = _exp_axis(axis2, qj[1])
                w2 = _mv(r_j, _mv(rm, axis2))
                w = np.concatenate([wa, w2[:, None]], axis=1)
                rm = _mm(rm, r2)
            else:  # planar: M = Trans(x u + y w) Rot(axis, angle)
                from .compiled import _plane_basis

                u, ww = _plane_basis(axis)
                pm = u[:, None] * qj[1] + ww[:, None] * qj[2]
                zc = np.zeros((3, 1, c))
                w = np.concatenate([wa, zc, zc], axis=1)
                lin0 = _mv(r_j, np.cross(pm, axis[:, None], axis=0))[:, None]
                v_loc = np.concatenate([lin0, _col(_mv(r_j, u), c), _col(_mv(r_j, ww), c)],
                                       axis=1)
        if dof:
            assert w is not None
            sw = s_world[:, c0:c0 + dof]
            sw[:3] = w
            # v = p_j × ω (+ the joint's own linear part), written in place
            pc = p_j[:, None, None] if p_j.ndim == 1 else p_j[:, None]
            tmp = np.empty(sw.shape[1:])
            for i in range(3):
                j, m = (i + 1) % 3, (i + 2) % 3
                np.multiply(pc[j], sw[m], out=sw[3 + i])
                np.multiply(pc[m], sw[j], out=tmp)
                sw[3 + i] -= tmp
                if v_loc is not None:
                    sw[3 + i] += v_loc[i]
        # T_child = T_joint M(q) inv(child_origin)
        r_c = r_j if rm is None else _mm(r_j, rm)
        local_p = pm
        if not plain_c:
            off = ci[:3, 3] if rm is None else _mv(rm, ci[:3, 3])
            local_p = off if local_p is None else local_p + _batch(off, local_p.shape)
            r_c = _mm(r_c, ci[:3, :3])
        rot[child] = r_c
        if local_p is None:
            pos[child] = p_j
        else:
            d = _mv(r_j, local_p)
            pos[child] = (p_j[:, None] if p_j.ndim == 1 and d.ndim > 1 else p_j) + d
    return rot, pos, s_world


def _frame(rot: list[FloatArray], pos: list[FloatArray], body: int, pose: FloatArray,
           *, rotation: bool = True) -> tuple[FloatArray, FloatArray]:
    """World rotation (the body's own when ``rotation`` is false: not needed) and
    origin of a frame fixed on ``body`` at ``pose``."""
    r = rot[body]
    p = pos[body]
    d = _mv(r, pose[:3, 3])
    if p.ndim == 1 and d.ndim > 1:
        p = p[:, None]
    return (_mm(r, pose[:3, :3]) if rotation else r), p + d


def _col(vec: FloatArray, c: int) -> FloatArray:
    """One world column ``(3, 1, C)`` from a constant (3,) or a batch (3, C)."""
    if vec.ndim == 1:
        return np.broadcast_to(vec[:, None, None], (3, 1, c))
    return vec[:, None]


def _batch(a: FloatArray, shape: tuple[int, ...]) -> FloatArray:
    """A constant (without the trailing batch axis) broadcast to ``shape``."""
    if a.ndim == len(shape):
        return a
    return np.broadcast_to(a[..., None], shape)


# ----------------------------------------------------------------------- entry
def _world_rows(w: FloatArray, ra: FloatArray) -> FloatArray | None:
    """Rows ``w`` (r, 3, C) of one half of ``W`` (fa's axes) in world axes, laid out
    ``[component, row, C]``: ``(Ra wᵀ)[i, r]``; None where the half is zero."""
    if not w.any():
        return None
    out: FloatArray = np.einsum("rjc,ijc->irc", w, ra)
    return out


def _shifted(om: FloatArray, v: FloatArray, point: FloatArray, tmp: FloatArray
             ) -> FloatArray:
    """``v − point × ω`` (3, L, C) of world twists (linear part at the origin) moved
    to ``point`` (3, C); ``tmp`` a scratch (L, C)."""
    u = np.empty(v.shape)
    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3
        # (v − p × ω)_i = v_i + p_k ω_j − p_j ω_k
        np.multiply(point[k], om[j], out=u[i])
        np.multiply(point[j], om[k], out=tmp)
        u[i] -= tmp
        u[i] += v[i]
    return u


def jacobians(cm: CompiledMechanism, q: FloatArray, *, chunk: int = CHUNK
              ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``J_C (B, k, n)``, ``J_T (B, m, n)`` and the residual norm ``(B,)`` at ``q``.

    The same values as :meth:`CompiledMechanism.closure` (``jc=True``) and
    :meth:`CompiledMechanism.task_jacobian` on :meth:`CompiledMechanism.kinematics`,
    to rounding; only for a mechanism that :func:`supports` accepts.

    Parameters
    ----------
    cm : CompiledMechanism
    q : ndarray, shape (B, n)
    chunk : int, optional
        Configurations per chunk.

    Returns
    -------
    J_C, J_T, residual
    """
    nb, n = q.shape
    m = len(cm.task_rows)
    # every entry of the outputs is written by _flush (the structural zeros from a
    # zeroed buffer), so they need no zeroing of their own
    j_c = np.empty((nb, cm.k, n))
    j_t = np.empty((nb, m, n))
    bufs = (np.zeros((min(FLUSH, nb), cm.k, n)), np.zeros((min(FLUSH, nb), m, n)))
    res2 = np.zeros(nb)
    for b0, c, jc_blocks, jt_blocks in _chunks(cm, q, chunk, res2):
        _flush(j_c, bufs[0], b0, c, jc_blocks)
        _flush(j_t, bufs[1], b0, c, jt_blocks)
    return j_c, j_t, np.sqrt(res2)


def block_jacobians(cm: CompiledMechanism, q: FloatArray, active: NDArray[np.bool_], *,
                    chunk: int = CHUNK) -> tuple[ChainBlocks, FloatArray, FloatArray] | None:
    """The block form of ``J_C`` (:class:`~manipulability.blocks.ChainBlocks`, flat
    batch ``(B,)``), ``J_T`` batch last ``(m, n, B)`` and the residual norm ``(B,)``:
    the values of :func:`jacobians`, bit for bit, written straight into the chains'
    blocks; ``None`` where the structural pattern of ``J_Cp`` has no chain structure
    (:func:`block_layout`). The dense ``J_C`` is never formed."""
    layout = block_layout(cm, active)
    if layout is None:
        return None
    nb, n = q.shape
    m = len(cm.task_rows)
    vals = [np.zeros((*cl.pattern.shape, cl.rows.shape[0], nb))
            for cl in layout.classes]
    free = np.zeros((len(layout.structure.free_rows), len(layout.free_pos), nb))
    j_t = np.zeros((m, n, nb))
    res2 = np.zeros(nb)

    def into(rows: slice, cols: slice, b0: int, c: int
             ) -> list[tuple[slice, FloatArray]] | None:
        pieces = layout.pieces(rows, cols)
        if pieces is None:
            return None
        ci, g = layout.destination(rows, cols)[:2]
        return [(sub, free[rs, cs, b0:b0 + c] if ci < 0 else vals[ci][rs, cs, g, b0:b0 + c])
                for sub, rs, cs in pieces]

    for b0, c, jc_blocks, jt_blocks in _chunks(cm, q, chunk, res2, into):
        b1 = b0 + c
        for rows, cols, blk in jc_blocks:
            ci, g, rp, cp = layout.destination(rows, cols)
            if ci < 0:
                free[rp[:, None], cp[None, :], b0:b1] = blk
            else:
                vals[ci][rp[:, None], cp[None, :], g, b0:b1] = blk
        for _, cols, blk in jt_blocks:
            j_t[:, cols, b0:b1] = blk
    classes = tuple(BlockClass(rows=cl.rows, cols=cl.cols, act=cl.act, values=v,
                               pattern=cl.pattern)
                    for cl, v in zip(layout.classes, vals, strict=True))
    blocks = ChainBlocks(structure=layout.structure, shape=(cm.k, n), active=layout.active,
                         passive=layout.passive, classes=classes, free=free,
                         batch_shape=(nb,))
    return blocks, j_t, np.sqrt(res2)


@dataclass(frozen=True, eq=False)
class _ClassLayout:
    rows: IntArray          # (G, r) rows of J_C
    cols: IntArray          # (G, p) private columns (indices into the passive joints)
    act: IntArray           # (G, a) active columns touched (indices into the active joints)
    pattern: NDArray[np.bool_]   # (r, p + s + a) structural nonzeros, every chain


@dataclass(frozen=True, eq=False)
class _Layout:
    """Where each entry of ``J_C`` goes in the block form (:func:`block_layout`)."""

    structure: ChainStructure
    active: IntArray
    passive: IntArray
    classes: tuple[_ClassLayout, ...]
    row_dest: IntArray      # (k, 3): class (−1: a free row), chain in the class, row in it
    col_pos: tuple[tuple[dict[int, int], ...], ...]   # per class, chain: column → position
    free_pos: dict[int, int]
    cache: dict[Any, Any]

    def pieces(self, rows: slice, cols: slice) -> list[tuple[slice, slice, slice]] | None:
        """The block of ``rows × cols`` as runs of columns whose destinations are runs:
        ``(joint columns, rows, columns in the block form)``; ``None`` where the rows
        are not a run."""
        key = ("pieces", rows.start, rows.stop, cols.start, cols.stop)
        hit = self.cache.get(key)
        if hit is None:
            _, _, rp, cp = self.destination(rows, cols)
            rs = index_run(rp)
            out: list[tuple[slice, slice, slice]] | None = None
            if rs is not None:
                out = []
                start = 0
                for j in range(1, len(cp) + 1):
                    if j == len(cp) or cp[j] != cp[j - 1] + 1:
                        out.append((slice(cols.start + start, cols.start + j), rs,
                                    slice(int(cp[start]), int(cp[j - 1]) + 1)))
                        start = j
            self.cache[key] = hit = (out,)
        return hit[0]

    def destination(self, rows: slice, cols: slice
                    ) -> tuple[int, int, IntArray, IntArray]:
        """``(class, chain, row positions, column positions)`` of a builder block; class
        −1: the free rows (chain unused)."""
        key = (rows.start, rows.stop, cols.start, cols.stop)
        hit = self.cache.get(key)
        if hit is None:
            d = self.row_dest[rows]
            ci, g = int(d[0, 0]), int(d[0, 1])
            if not ((d[:, 0] == ci).all() and (d[:, 1] == g).all()):
                raise AssertionError("a builder block spans two chains")   # pragma: no cover
            pos = self.free_pos if ci < 0 else self.col_pos[ci][g]
            cp = np.array([pos[j] for j in range(cols.start, cols.stop)], dtype=np.intp)
            hit = (ci, g, np.asarray(d[:, 2], dtype=np.intp), cp)
            self.cache[key] = hit
        return hit


def structural_pattern(cm: CompiledMechanism, n: int) -> NDArray[np.bool_]:
    """The entries of ``J_C`` (k, n) the builder may write: each loop's and contact's
    rows over the joint columns on its path (and a contact's own columns); ``n``
    columns."""
    plan = _plan_of(cm)
    pat = np.zeros((cm.k, n), dtype=bool)
    for i, runs in enumerate(plan.loops):
        rows = slice(int(cm.loop_jc_rows[i]), int(cm.loop_jc_rows[i + 1]))
        for sl, _ in runs:
            pat[rows, sl] = True
    c0 = int(cm.loop_jc_rows[-1])
    for i, runs in enumerate(plan.contacts):
        rows = slice(c0 + 6 * i, c0 + 6 * (i + 1))
        for sl, _ in runs:
            pat[rows, sl] = True
        pat[rows, int(cm.contact_col[i]):int(cm.contact_col[i + 1])] = True
    return pat


def block_layout(cm: CompiledMechanism, active: NDArray[np.bool_]) -> _Layout | None:
    """The chain structure of the builder's structural pattern of ``J_Cp``
    (:func:`structural_pattern`, :func:`manipulability.structure.detect_chains`) and
    where each entry goes in the block form; ``None`` without one. Built once per
    active mask and kept on ``cm``."""
    cache = cm.__dict__.setdefault("_block_layouts", {})
    key = np.asarray(active, dtype=bool).tobytes()
    if key in cache:
        return cache[key]
    act_j = np.flatnonzero(active).astype(np.intp)
    pas_j = np.flatnonzero(~np.asarray(active, dtype=bool)).astype(np.intp)
    pat = structural_pattern(cm, len(active))
    structure = detect_chains(pat[:, pas_j])
    layout = None if structure is None else _make_layout(pat, structure, act_j, pas_j)
    cache[key] = layout
    return layout


def _make_layout(pat: NDArray[np.bool_], structure: ChainStructure, act_j: IntArray,
                 pas_j: IntArray) -> _Layout:
    k = pat.shape[0]
    sh_j = pas_j[structure.shared]
    pat_a = pat[:, act_j]
    row_dest = np.full((k, 3), -1, dtype=np.intp)
    classes: list[_ClassLayout] = []
    col_pos: list[tuple[dict[int, int], ...]] = []
    for ci, (rows, cols) in enumerate(structure.classes()):
        g_n = rows.shape[0]
        act = touched_active(pat_a, rows)
        a = act.shape[1]
        pos = []
        pattern = np.zeros((rows.shape[1], cols.shape[1] + len(sh_j) + a), dtype=bool)
        for g in range(g_n):
            colidx = np.concatenate([pas_j[cols[g]], sh_j, act_j[act[g]]])
            pos.append({int(j): i for i, j in enumerate(colidx)})
            row_dest[rows[g], 0], row_dest[rows[g], 1] = ci, g
            row_dest[rows[g], 2] = np.arange(rows.shape[1])
            pattern |= pat[np.ix_(rows[g], colidx)]
        col_pos.append(tuple(pos))
        classes.append(_ClassLayout(rows=rows, cols=cols, act=act, pattern=pattern))
    free = structure.free_rows
    row_dest[free, 2] = np.arange(len(free))
    fcols = np.concatenate([sh_j, act_j])
    return _Layout(structure=structure, active=act_j, passive=pas_j, classes=tuple(classes),
                   row_dest=row_dest, col_pos=tuple(col_pos),
                   free_pos={int(j): i for i, j in enumerate(fcols)}, cache={})


def _chunks(cm: CompiledMechanism, q: FloatArray, chunk: int, res2: FloatArray,
            into: Callable[[slice, slice, int, int],
                           list[tuple[slice, FloatArray]] | None] | None = None
            ) -> Iterator[tuple[int, int, list[_Block], list[_Block]]]:
    """Per chunk of ``chunk`` configurations: ``(b0, c, J_C blocks, J_T blocks)``, each
    block ``(rows, cols, (r, L, c))`` batch last; the squared closure residual added
    to ``res2``. ``into(rows, cols, b0, c)``, where given, may return views of the
    caller's output for a loop's block, ``(sub-columns, (r, L', c))`` covering
    ``cols``: the block is written there and not listed."""
    from .compiled import JOINT_CODES

    nb = q.shape[0]
    plan = _plan_of(cm)
    want = [int(t) for t in cm.task_rows]
    for b0 in range(0, nb, chunk):
        b1 = min(nb, b0 + chunk)
        c = b1 - b0
        qc = np.ascontiguousarray(q[b0:b1].T)
        rot, pos, s_world = _kinematics(cm, qc)
        sq = res2[b0:b1]
        blocks: tuple[list[_Block], list[_Block]] = ([], [])
        for i in range(len(cm.loop_names)):
            r0, r1 = int(cm.loop_rows[i]), int(cm.loop_rows[i + 1])
            if r1 == r0:
                continue
            spherical = int(cm.loop_type[i]) == JOINT_CODES["spherical"]
            ra, pa = _frame(rot, pos, int(cm.loop_parent[i]), cm.loop_origin[i])
            rb, pb = _frame(rot, pos, int(cm.loop_child[i]), cm.loop_child_origin[i],
                            rotation=not spherical)
            ra = _batch(ra, (3, 3, c))
            pa, pb = _batch(pa, (3, c)), _batch(pb, (3, c))
            w_ang: FloatArray | None = None
            w_lin: FloatArray | None = ra
            if spherical:
                res = _mtv(ra, pb - pa)                                    # (3, C)
                # W = [0 | I] in fa's axes: in world axes its rows are Ra's columns
            else:
                # the residual rows and W (r, 6) in the parent cut-joint frame's axes
                res_f, w_f = cm._cut_rows(i, ra.transpose(2, 0, 1), pa.T,
                                          _batch(rb, (3, 3, c)).transpose(2, 0, 1), pb.T)
                res = res_f.T
                w_rows = w_f.transpose(1, 2, 0)                            # (r, 6, C)
                # each half of W in world axes, (Ra wᵀ)[i, r]; a structurally zero half
                # (the rows of one kind of constraint) stays None
                w_ang, w_lin = (_world_rows(w_rows[:, h:h + 3], ra) for h in (0, 3))
            for row in res:
                sq += row * row
            if not plan.loops[i]:
                continue
            # rows = W_ω·ω + W_v·(v − pb × ω) = (W_ω − W_v × pb)·ω + W_v·v: one
            # (6, r) coefficient array per configuration applied to the twists [ω; v]
            nr = r1 - r0
            coef = np.zeros((6, nr, c))
            if w_lin is not None:
                coef[3:] = w_lin
                coef[:3] = np.cross(pb[:, None], w_lin, axis=0)
            if w_ang is not None:
                coef[:3] += w_ang
            neg = -coef if any(sgn < 0 for _, sgn in plan.loops[i]) else coef
            jr0 = int(cm.loop_jc_rows[i])
            rows = slice(jr0, jr0 + nr)
            for sl, sgn in plan.loops[i]:
                cf = coef if sgn > 0 else neg
                pieces = None if into is None else into(rows, sl, b0, c)
                if pieces is None:
                    blk = np.empty((nr, sl.stop - sl.start, c))
                    pieces = [(sl, blk)]
                    blocks[0].append((rows, sl, blk))
                for sub, out in pieces:
                    for r in range(nr):     # row by row: faster than one 3-d einsum
                        np.einsum("kc,klc->lc", cf[:, r], s_world[:, sub], out=out[r])
        for i in range(len(cm.contact_names)):
            _contact(cm, i, rot, pos, s_world, qc, sq, plan.contacts[i], blocks[0])
        # the task point's twist [ω; v − point × ω] over the task body's path
        if want and plan.task:
            r_t, p_t = rot[cm.task_body], pos[cm.task_body]
            d = _mv(r_t, cm.task_point)
            point = _batch(p_t, (3, c)) + (d if d.ndim > 1 else d[:, None])
            for sl, _ in plan.task:
                om, v = s_world[:3, sl], s_world[3:, sl]
                lin = _shifted(om, v, point, np.empty(om.shape[1:])) \
                    if any(t >= 3 for t in want) else v
                blk = np.stack([om[t] if t < 3 else lin[t - 3] for t in want])
                blocks[1].append((slice(0, len(want)), sl, blk))
        yield b0, c, blocks[0], blocks[1]


def _contact(cm: CompiledMechanism, i: int, rot: list[FloatArray], pos: list[FloatArray],
             s_world: FloatArray, qc: FloatArray, sq: FloatArray,
             runs: tuple[tuple[slice, float], ...], blocks: list[_Block]) -> None:
    """Contact ``i`` (see :meth:`CompiledMechanism.closure`): its residual
    ``log(G(W)⁻¹ F_a⁻¹ F_b)`` added to ``sq`` (squared), and its six rows of ``J_C``
    appended to ``blocks``: the relative twist at ``fb``'s origin in ``fb``'s axes,
    ``[Rbᵀ ω; Rbᵀ (v − p_b × ω)]`` over the path, minus the body twist of
    ``G(W) = Trans(V W) Rot(exp(Ω W))``, ``[J_r(Ω W) Ω; Rot(Ω W)ᵀ V]``, in the
    contact's own columns."""
    c = qc.shape[1]
    ra, pa = _frame(rot, pos, int(cm.contact_parent[i]), cm.contact_origin[i])
    rb, pb = _frame(rot, pos, int(cm.contact_child[i]), cm.contact_child_origin[i])
    ra, rb = _batch(ra, (3, 3, c)), _batch(rb, (3, 3, c))
    pa, pb = _batch(pa, (3, c)), _batch(pb, (3, c))
    basis = cm.contact_basis[i]                   # Hᵀ = [Ω; V], (6, r)
    cs = slice(int(cm.contact_col[i]), int(cm.contact_col[i + 1]))
    w = qc[cs]                                    # (r, C)
    phi = basis[:3] @ w                           # (3, C)
    rg = _exp(phi)
    t = np.zeros((c, 4, 4))
    t[:, :3, :3] = np.einsum("kic,kjc->cij", rg, np.einsum("kic,kjc->ijc", ra, rb))
    t[:, :3, 3] = _mtv(rg, _mtv(ra, pb - pa) - basis[3:] @ w).T
    t[:, 3, 3] = 1.0
    res = log_transform(t, check=False)           # (C, 6)
    sq += np.einsum("cr,cr->c", res, res)
    row0 = int(cm.loop_jc_rows[-1]) + 6 * i
    if runs:
        coef = np.zeros((6, 6, c))                # [component, row, C]
        coef[:3, :3] = rb                         # angular rows: Rbᵀ ω
        coef[3:, 3:] = rb                         # linear rows: Rbᵀ (v − p_b × ω)
        coef[:3, 3:] = np.cross(pb[:, None], rb, axis=0)
        neg = -coef if any(sgn < 0 for _, sgn in runs) else coef
        for sl, sgn in runs:
            blk = np.einsum("kic,klc->ilc", coef if sgn > 0 else neg, s_world[:, sl])
            blocks.append((slice(row0, row0 + 6), sl, blk))
    if cs.stop > cs.start:
        jr = right_jacobian(np.concatenate([phi.T, np.zeros((c, 3))], axis=-1),
                            check=False)[:, :3, :3]
        own = np.empty((6, cs.stop - cs.start, c))
        own[:3] = -np.einsum("cij,jr->irc", jr, basis[:3])
        own[3:] = -np.einsum("jic,jr->irc", rg, basis[3:])
        blocks.append((slice(row0, row0 + 6), cs, own))


def _flush(out: FloatArray, buf: FloatArray, b0: int, c: int, blocks: list[_Block]) -> None:
    """Write a chunk's blocks ``(rows, cols, (r, L, C))`` into the batch-first ``out``
    at configuration ``b0``: :data:`FLUSH` configurations at a time into ``buf`` (which
    stays in cache and keeps zeros wherever no block writes), then one contiguous copy.
    Strided writes straight into ``out`` would fetch each of its cache lines once per
    block (``c`` configurations in the chunk)."""
    if not blocks:
        out[b0:b0 + c] = 0.0
        return
    f = buf.shape[0]
    for s0 in range(0, c, f):
        s1 = min(c, s0 + f)
        part = buf[:s1 - s0]
        for rows, cols, blk in blocks:
            part[:, rows, cols] = blk[..., s0:s1].transpose(2, 0, 1)
        out[b0 + s0:b0 + s1] = part
