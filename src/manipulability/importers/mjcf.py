"""MuJoCo (MJCF) models → :class:`~manipulability.multibody.Mechanism`, through the
``mujoco`` package (``pip install "manipulability[mjcf]"``).

The compiled ``mujoco.MjModel`` is read (so everything MuJoCo's compiler resolves —
defaults, ``childclass``, ``<include>``, angle units, ``fromto`` — is resolved as
MuJoCo does):

* **Bodies and joints.** Each MuJoCo body becomes a body of the same name, the world
  body the ground ``"world"``. A body without joints is welded to its parent (a
  ``fixed`` joint ``{body}:fixed``); a body with several joints gets intermediate
  bodies ``{body}:{joint}``. ``hinge`` → ``revolute`` about ``axis`` through
  ``pos``; ``slide`` → ``prismatic``; ``ball`` → ``spherical`` about ``pos``;
  ``free`` → ``floating`` (top-level bodies only).
* **Coordinates.** Hinge and slide coordinates are MuJoCo's ``qpos`` (the ``ref``
  offset is built into the joint frame). A ball joint's coordinates are the
  rotation vector of its quaternion, its rates the angular velocity about the
  parent-side joint axes; MuJoCo's ``qvel`` is the angular velocity in the child's
  axes: ``qvel = Rᵀ θ̇``. A free joint's coordinates are ``(rotation vector,
  position)``, its rates ``(ω world, ṗ world)``; MuJoCo's are ``(ṗ world, ω
  local)``. :func:`qpos_from_q`, :func:`q_from_qpos` and :func:`velocity_map`
  convert; ``J_ours = J_mujoco · velocity_map(q)``.
* **Equality constraints** (active at ``qpos0``): ``connect`` → a ``spherical``
  loop closure at the two anchors (``revolute`` about the plane normal with
  ``planar=True``); ``weld`` → a ``fixed`` loop closure whose cut frames sit at
  the anchor (MuJoCo's ``relpose``, or the two sites); ``joint`` → a
  :class:`~manipulability.importers.JointCoupling` (``polycoef``). ``tendon`` and
  flex equalities are refused.
* **Actuators** define the active joints: every actuator with a joint transmission
  makes its (hinge or slide) joint active. Its ``forcerange`` times ``gear`` (and
  the joint's ``actuatorfrcrange``) give the torque limits; joint ``range`` the
  position limits. MJCF has no rate limits.

Constraint rows and MuJoCo's ``efc_J`` (at an assembled configuration, columns
through :func:`velocity_map`): a connect's three rows are ``efc = −R_1 · J_C``
(``R_1`` the world rotation of ``body1``); a weld's translational rows are
``efc[:3] = −R_c · J_C[3:]`` (``R_c`` the world rotation of the cut frame on
``body1``: ``body1`` turned by ``relpose``, or ``site1``) and its rotational rows
``efc[3:] = −(s/2) · J_C[:3]`` (``s`` the ``torquescale``; MuJoCo's rows derive from
half the quaternion error); a joint equality's row is ``J_C``'s coupling row
itself. ``tests/test_importers_mjcf.py`` checks all of them to 1e-10.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import readonly
from ..errors import InputError, ModelError
from ..multibody import TASK_COMPONENTS, Joint, LoopClosure, Mechanism, Task
from ..spatial import (
    exp_rotation,
    log_rotation,
    make_transform,
    quaternion_from_rotation,
    rotation_from_quaternion,
)
from ._model import ImportedModel, JointCoupling

FloatArray = NDArray[np.float64]

__all__ = ["GROUND", "load_mjcf", "q_from_qpos", "qpos_from_q", "velocity_map"]

#: Name of the ground body of an imported MJCF model (MuJoCo's world body).
GROUND = "world"
#: Largest MJCF file read directly (bytes).
MAX_MJCF_BYTES = 32 * 1024 * 1024


def _mujoco() -> Any:
    try:
        import mujoco
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("reading MJCF models needs the optional dependency 'mujoco'; "
                          "install it with pip install \"manipulability[mjcf]\"") from exc
    return mujoco


def _name(mujoco: Any, m: Any, kind: Any, i: int, fallback: str) -> str:
    return mujoco.mj_id2name(m, kind, i) or fallback


def _compile(source: Any) -> tuple[Any, str]:
    mujoco = _mujoco()
    if isinstance(source, mujoco.MjModel):
        return source, "<MjModel>"
    if isinstance(source, str) and "<mujoco" in source:
        try:
            return mujoco.MjModel.from_xml_string(source), "<string>"
        except ValueError as exc:
            raise ModelError(f"MuJoCo cannot compile the MJCF string: {exc}") from None
    path = Path(os.fspath(source))
    if not path.is_file():
        raise ModelError(f"MJCF file {str(path)!r} does not exist or is not a regular file")
    if path.stat().st_size > MAX_MJCF_BYTES:
        raise ModelError(f"MJCF file {str(path)!r} is larger than {MAX_MJCF_BYTES} bytes")
    try:
        return mujoco.MjModel.from_xml_path(str(path)), str(path)
    except ValueError as exc:
        raise ModelError(f"MuJoCo cannot compile {str(path)!r}: {exc}") from None


def load_mjcf(source: Any, *, task_site: str | None = None, task_body: str | None = None,
              task_point: ArrayLike = (0.0, 0.0, 0.0),
              components: Sequence[str] = TASK_COMPONENTS, active: Sequence[str] | None = None,
              planar: bool = False, name: str | None = None) -> ImportedModel:
    """An MJCF model (file, XML string or compiled ``mujoco.MjModel``) as an
    :class:`~manipulability.importers.ImportedModel`.

    Parameters
    ----------
    source : str, path-like or mujoco.MjModel
    task_site : str, optional
        The task point: this site (on its body). ``J_T`` is then MuJoCo's
        ``mj_jacSite`` reordered ``[ω; v]`` (columns through :func:`velocity_map`).
    task_body : str, optional
        Or a body, with ``task_point`` in its frame. Default: the last body.
    components : sequence of str
        Task components (default all six).
    active : sequence of str, optional
        Active joints by name (default: the joints driven by actuators).
    planar : bool
        Declare the mechanism planar (motion in the world xy plane): ``connect``
        constraints become revolute pins about the plane normal (2 rows instead of
        3, so a planar loop is not reported as hyperstatic) and ``components`` must be
        among ``wz, vx, vy``.
    name : str, optional

    Returns
    -------
    ImportedModel
        ``metadata["joints"]``: per MuJoCo joint ``(name, type, qposadr, dofadr,
        column)``; ``metadata["bodies"]``: MuJoCo body id → mechanism body name.

    Raises
    ------
    ModelError
        MuJoCo cannot compile the model; an unsupported equality, actuator or joint
        placement; unknown names.
    """
    mujoco = _mujoco()
    m, label = _compile(source)
    obj = mujoco.mjtObj
    jt = mujoco.mjtJoint
    body_names = [GROUND] + [_name(mujoco, m, obj.mjOBJ_BODY, b, f"body{b}")
                             for b in range(1, m.nbody)]
    if "ground" in body_names:
        raise ModelError(f"{label}: a body is named 'ground', the reserved name of the fixed "
                         "body; rename it")
    joint_names = [_name(mujoco, m, obj.mjOBJ_JOINT, j, f"joint{j}") for j in range(m.njnt)]
    bodies: list[str] = []
    joints: list[Joint] = []
    meta_joints: list[tuple[str, str, int, int, int]] = []
    column = 0
    lower: list[float] = []
    upper: list[float] = []
    torque: list[float] = []
    q0: list[float] = []
    act_joint = _actuated_joints(mujoco, m, joint_names, label)
    wanted = set(act_joint) if active is None else set(active)
    unknown = [a for a in wanted if a not in joint_names]
    if unknown:
        raise ModelError(f"active: unknown joint {unknown[0]!r}; expected one of: "
                         f"{', '.join(joint_names)}")
    for b in range(1, m.nbody):
        bname = body_names[b]
        parent = body_names[int(m.body_parentid[b])]
        t_pb = make_transform(rotation_from_quaternion(m.body_quat[b]), m.body_pos[b])
        jids = list(range(int(m.body_jntadr[b]), int(m.body_jntadr[b]) + int(m.body_jntnum[b])))
        if not jids:
            bodies.append(bname)
            joints.append(Joint(f"{bname}:fixed", "fixed", parent, bname, t_pb))
            continue
        prev, pose = parent, t_pb
        for k, j in enumerate(jids):
            jname = joint_names[j]
            child = bname if k == len(jids) - 1 else f"{bname}:{jname}"
            bodies.append(child)
            kind = int(m.jnt_type[j])
            anchor = make_transform(np.eye(3), m.jnt_pos[j])
            axis = np.asarray(m.jnt_axis[j], dtype=float)
            qa = int(m.jnt_qposadr[j])
            is_active = jname in wanted
            if kind == jt.mjJNT_HINGE:
                ref = float(m.qpos0[qa])
                origin = pose @ anchor @ make_transform(exp_rotation(-ref * axis))
                joints.append(Joint(jname, "revolute", prev, child, origin, axis,
                                    active=is_active, child_origin=anchor))
                typ, dof, q0j = "hinge", 1, [ref]
            elif kind == jt.mjJNT_SLIDE:
                ref = float(m.qpos0[qa])
                origin = pose @ make_transform(np.eye(3), -ref * axis)
                joints.append(Joint(jname, "prismatic", prev, child, origin, axis,
                                    active=is_active))
                typ, dof, q0j = "slide", 1, [ref]
            elif kind == jt.mjJNT_BALL:
                if is_active:
                    raise ModelError(f"joint {jname!r}: an actuated ball joint is not "
                                     "supported (actuate hinge or slide joints)")
                joints.append(Joint(jname, "spherical", prev, child, pose @ anchor,
                                    child_origin=anchor))
                typ, dof = "ball", 3
                q0j = list(log_rotation(rotation_from_quaternion(m.qpos0[qa:qa + 4])))
            elif kind == jt.mjJNT_FREE:
                if prev != GROUND or k:
                    raise ModelError(f"joint {jname!r}: a free joint must be the only joint "
                                     "of a top-level body")
                if is_active:
                    raise ModelError(f"joint {jname!r}: a free joint cannot be active")
                joints.append(Joint(jname, "floating", prev, child))
                typ, dof = "free", 6
                q0j = [*log_rotation(rotation_from_quaternion(m.qpos0[qa + 3:qa + 7])), *m.qpos0[qa:qa + 3]]
            else:  # pragma: no cover - MuJoCo has four joint types
                raise ModelError(f"joint {jname!r}: unknown MuJoCo joint type {kind}")
            meta_joints.append((jname, typ, qa, int(m.jnt_dofadr[j]), column))
            column += dof
            limited = bool(m.jnt_limited[j]) and typ in ("hinge", "slide")
            lower += [float(m.jnt_range[j, 0]) if limited else -np.inf] * dof
            upper += [float(m.jnt_range[j, 1]) if limited else np.inf] * dof
            torque += [act_joint.get(jname, np.inf) if typ in ("hinge", "slide") else np.inf] * dof
            if typ in ("hinge", "slide") and bool(m.jnt_actfrclimited[j]):
                torque[-1] = min(torque[-1], _symmetric(m.jnt_actfrcrange[j]))
            q0 += q0j
            prev, pose = child, np.eye(4)
    tree = Mechanism(tuple(bodies), tuple(joints), (), Task(bodies[-1] if bodies else GROUND),
                     ground=GROUND)
    q_ref = np.array(q0)
    loops, couplings = _equalities(mujoco, m, body_names, joint_names, tree, q_ref, planar,
                                   label)
    if task_site is not None:
        sid = mujoco.mj_name2id(m, obj.mjOBJ_SITE, task_site)
        if sid < 0:
            sites = [_name(mujoco, m, obj.mjOBJ_SITE, s, f"site{s}") for s in range(m.nsite)]
            raise ModelError(f"task_site: unknown site {task_site!r}; expected one of: "
                             f"{', '.join(sites)}")
        task = Task(body_names[int(m.site_bodyid[sid])], m.site_pos[sid], tuple(components))
    else:
        body = task_body or (bodies[-1] if bodies else GROUND)
        if body not in body_names:
            raise ModelError(f"task_body: unknown body {body!r}; expected one of: "
                             f"{', '.join(body_names[1:])}")
        task = Task(body, task_point, tuple(components))
    model_name = name or bytes(m.names).split(b"\0", 1)[0].decode() or Path(label).stem
    mech = Mechanism(tuple(bodies), tuple(joints), tuple(loops), task, name=model_name,
                     description=f"MJCF model {label}", ground=GROUND, planar=planar)
    meta = {"joints": tuple(meta_joints), "nq": int(m.nq), "nv": int(m.nv),
            "bodies": dict(enumerate(body_names))}
    return ImportedModel(mech, label, "mjcf", lower, upper, None, torque, tuple(couplings),
                         q_ref, meta)


def _symmetric(rng: ArrayLike) -> float:
    lo, hi = (float(x) for x in np.asarray(rng, dtype=float))
    return min(-lo, hi) if lo < 0.0 < hi else np.inf


def _actuated_joints(mujoco: Any, m: Any, joint_names: list[str], label: str
                     ) -> dict[str, float]:
    """Joint name → torque limit (``inf`` if none) of each actuated joint."""
    out: dict[str, float] = {}
    trn = mujoco.mjtTrn
    for a in range(m.nu):
        aname = _name(mujoco, m, mujoco.mjtObj.mjOBJ_ACTUATOR, a, f"actuator{a}")
        if int(m.actuator_trntype[a]) != trn.mjTRN_JOINT:
            raise ModelError(f"{label}: actuator {aname!r} has a transmission other than a "
                             "joint (tendon, site, slider-crank, body); only joint actuators "
                             "define active joints here (pass active= to choose by hand)")
        j = int(m.actuator_trnid[a, 0])
        gear = abs(float(m.actuator_gear[a, 0]))
        limit = np.inf
        if bool(m.actuator_forcelimited[a]):
            limit = gear * _symmetric(m.actuator_forcerange[a])
        name = joint_names[j]
        out[name] = min(out.get(name, np.inf), limit) if name in out else limit
    return out


def _equalities(mujoco: Any, m: Any, body_names: list[str], joint_names: list[str],
                tree: Mechanism, q_ref: FloatArray, planar: bool, label: str
                ) -> tuple[list[LoopClosure], list[JointCoupling]]:
    eq = mujoco.mjtEq
    obj = mujoco.mjtObj
    loops: list[LoopClosure] = []
    couplings: list[JointCoupling] = []
    poses = tree.forward(q_ref)
    for i in range(m.neq):
        if not bool(m.eq_active0[i]):
            continue
        ename = _name(mujoco, m, obj.mjOBJ_EQUALITY, i, f"equality{i}")
        kind = int(m.eq_type[i])
        data = np.asarray(m.eq_data[i], dtype=float)
        sites = int(m.eq_objtype[i]) == obj.mjOBJ_SITE
        o1, o2 = int(m.eq_obj1id[i]), int(m.eq_obj2id[i])
        if kind in (eq.mjEQ_CONNECT, eq.mjEQ_WELD):
            if sites:
                b1, b2 = int(m.site_bodyid[o1]), int(m.site_bodyid[o2])
                f1 = make_transform(rotation_from_quaternion(m.site_quat[o1]), m.site_pos[o1])
                f2 = make_transform(rotation_from_quaternion(m.site_quat[o2]), m.site_pos[o2])
            else:
                b1, b2 = o1, o2
                if kind == eq.mjEQ_CONNECT:
                    f1 = make_transform(np.eye(3), data[0:3])
                    f2 = make_transform(np.eye(3), data[3:6])
                else:
                    f1 = make_transform(rotation_from_quaternion(data[6:10]), data[3:6])
                    f2 = make_transform(np.eye(3), data[0:3])
            n1, n2 = body_names[b1], body_names[b2]
            if kind == eq.mjEQ_CONNECT:
                p1 = make_transform(np.eye(3), f1[:3, 3])
                p2 = make_transform(np.eye(3), f2[:3, 3])
                if planar:
                    axis = poses[n1][:3, :3].T @ np.array([0.0, 0.0, 1.0])
                    loops.append(LoopClosure(ename, "revolute", n1, n2, p1, p2, axis))
                else:
                    loops.append(LoopClosure(ename, "spherical", n1, n2, p1, p2))
            else:
                loops.append(LoopClosure(ename, "fixed", n1, n2, f1, f2))
        elif kind == eq.mjEQ_JOINT:
            j1 = joint_names[o1]
            j2 = None if o2 < 0 else joint_names[o2]
            r1 = float(m.qpos0[int(m.jnt_qposadr[o1])])
            r2 = 0.0 if o2 < 0 else float(m.qpos0[int(m.jnt_qposadr[o2])])
            for jj in (o1, o2):
                if jj >= 0 and int(m.jnt_type[jj]) not in (mujoco.mjtJoint.mjJNT_HINGE,
                                                           mujoco.mjtJoint.mjJNT_SLIDE):
                    raise ModelError(f"equality {ename!r}: joint couplings need hinge or "
                                     f"slide joints; {joint_names[jj]!r} is not one")
            coef = np.trim_zeros(data[:5], "b")
            couplings.append(JointCoupling(ename, j1, j2, tuple(float(c) for c in coef) or (0.0,),
                                           (r1, r2)))
        else:
            names = {int(v): k for k, v in eq.__members__.items()}
            raise ModelError(f"{label}: equality {ename!r} of type {names.get(kind, kind)} is "
                             "not supported (connect, weld and joint are)")
    return loops, couplings


def _joint_table(model: ImportedModel) -> tuple[tuple[str, str, int, int, int], ...]:
    if model.format != "mjcf" or "joints" not in model.metadata:
        raise InputError("expected a model imported by load_mjcf")
    return tuple(model.metadata["joints"])


def qpos_from_q(model: ImportedModel, q: ArrayLike) -> FloatArray:
    """MuJoCo's ``qpos`` (shape ``(nq,)``) of the coordinates ``q`` of an imported
    model."""
    qq = np.asarray(q, dtype=float)
    out = np.zeros(int(model.metadata["nq"]))
    for _, typ, qa, _, c in _joint_table(model):
        if typ in ("hinge", "slide"):
            out[qa] = qq[c]
        elif typ == "ball":
            out[qa:qa + 4] = quaternion_from_rotation(exp_rotation(qq[c:c + 3]))
        else:
            out[qa:qa + 3] = qq[c + 3:c + 6]
            out[qa + 3:qa + 7] = quaternion_from_rotation(exp_rotation(qq[c:c + 3]))
    return out


def q_from_qpos(model: ImportedModel, qpos: ArrayLike) -> FloatArray:
    """The coordinates ``q`` of an imported model at MuJoCo's ``qpos``."""
    qp = np.asarray(qpos, dtype=float)
    out = np.zeros(model.n)
    for _, typ, qa, _, c in _joint_table(model):
        if typ in ("hinge", "slide"):
            out[c] = qp[qa]
        elif typ == "ball":
            out[c:c + 3] = log_rotation(rotation_from_quaternion(qp[qa:qa + 4]))
        else:
            out[c:c + 3] = log_rotation(rotation_from_quaternion(qp[qa + 3:qa + 7]))
            out[c + 3:c + 6] = qp[qa:qa + 3]
    return out


def velocity_map(model: ImportedModel, q: ArrayLike) -> FloatArray:
    """``Φ`` with ``qvel = Φ θ̇`` (shape ``(nv, n)``): MuJoCo's velocities of the
    rates of an imported model at ``q``; ``J_ours = J_mujoco Φ``."""
    qq = np.asarray(q, dtype=float)
    out = np.zeros((int(model.metadata["nv"]), model.n))
    for _, typ, _, da, c in _joint_table(model):
        if typ in ("hinge", "slide"):
            out[da, c] = 1.0
        elif typ == "ball":
            out[da:da + 3, c:c + 3] = exp_rotation(qq[c:c + 3]).T
        else:
            out[da:da + 3, c + 3:c + 6] = np.eye(3)
            out[da + 3:da + 6, c:c + 3] = exp_rotation(qq[c:c + 3]).T
    return readonly(out)
