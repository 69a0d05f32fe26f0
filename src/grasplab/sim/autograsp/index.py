"""Where the hand's joints and geoms sit in the autograsp model, as arrays built once.

Notation of the shapes: B hand copies, G collision geoms per copy, J closing joints, F fingers
that close (groups of closing joints), ``ngeom`` geoms in the whole model.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from scipy.spatial import ConvexHull, QhullError

from grasplab.errors import SimError
from grasplab.geometry import ObjectModel
from grasplab.hands import Hand
from grasplab.sim.autograsp.model import HAND_CONTYPE, copy_prefix
from grasplab.sim.autograsp.result import PALM_FINGER
from grasplab.util import frozen

__all__ = ["HandIndex"]

_HINGE = int(mujoco.mjtJoint.mjJNT_HINGE)


@dataclass(frozen=True, eq=False)
class HandIndex:
    """Ids and relations of the hand copies in a compiled autograsp model (read-only arrays).

    Attributes:
        batch: B. n_geoms: G. n_joints: J. n_fingers: F.
        table_geom: id of the table plane.
        hand_geoms: (B, G) geom ids of each copy's collision geoms (same order in every copy).
        flat_of_geom: (ngeom,) ``b * G + g`` of a hand geom, -1 for the object and the table.
        is_table: (ngeom,) True for the table plane.
        root_body: (B,) body id of each copy's root (the palm).
        geom_is_root: (G,) the geom belongs to the root body.
        geom_link: G body names (no prefix) of the geoms. geom_name: G geom names.
        finger_names: the hand's fingers, ``hand.fingers`` order.
        geom_finger: (G,) finger index of each geom's link, ``PALM_FINGER`` for the palm.
        geom_rbound: (G,) bounding-sphere radius [m]. geom_type: (G,) ``mjtGeom``.
        geom_size: (G, 3) MuJoCo size parameters [m].
        joint_names: J closing joints, ``hand.closing`` order.
        joint_ids: (B, J) joint ids. joint_qadr: (B, J) their qpos addresses.
        speed: (J,) closing speeds [rad/s or m/s]. hinge: (J,) hinge (else slide) joints.
        lower, upper: (J,) open and closed limits [rad or m]. joint_limits: (J, 2) both.
        joint_group: (J,) closing group (finger) of each joint, 0..F-1.
        joint_in_group: (J, F) one-hot of ``joint_group``.
        joint_finger: (J,) finger index of each joint (``hand.fingers`` order).
        moves: (J, G) geom g moves when joint j turns (g lies in j's subtree).
        moves_speed: (J, G) ``moves`` times the joint's speed.
        own_joint: (G,) the deepest closing joint that moves a geom, -1 if none.
        geom_group: (G,) the closing group of ``own_joint``, -1 if none.
        geom_in_group: (G, F) one-hot of ``geom_group``.
        tips: per finger ("site" or "body", (B,) ids) where its fingertip is read.
        copy_qadr: per copy, joint name (no prefix) -> qpos address.
        mocap: (B,) mocap index of each copy's base.
        part_planes: object geom id -> (A (m, 3), c (m,)) facet planes of the convex piece,
            ``A x + c = 0`` with outward unit normals A.
    """

    batch: int
    n_geoms: int
    n_joints: int
    n_fingers: int
    table_geom: int
    hand_geoms: np.ndarray
    flat_of_geom: np.ndarray
    is_table: np.ndarray
    root_body: np.ndarray
    geom_is_root: np.ndarray
    geom_link: tuple
    geom_name: tuple
    finger_names: tuple
    geom_finger: np.ndarray
    geom_rbound: np.ndarray
    geom_type: np.ndarray
    geom_size: np.ndarray
    joint_names: tuple
    joint_ids: np.ndarray
    joint_qadr: np.ndarray
    speed: np.ndarray
    hinge: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    joint_limits: np.ndarray
    joint_group: np.ndarray
    joint_in_group: np.ndarray
    joint_finger: np.ndarray
    moves: np.ndarray
    moves_speed: np.ndarray
    own_joint: np.ndarray
    geom_group: np.ndarray
    geom_in_group: np.ndarray
    tips: tuple
    copy_qadr: tuple
    mocap: np.ndarray
    part_planes: dict

    def __post_init__(self):
        for k, v in vars(self).items():
            if isinstance(v, np.ndarray):
                frozen(v)

    @classmethod
    def of(cls, m: mujoco.MjModel, hand: Hand, obj: ObjectModel, batch: int) -> "HandIndex":
        """The index of a model built by :func:`~grasplab.sim.autograsp.model.build_model`.

        Raises:
            SimError: the hand has no collision geom, or a closing joint without a closed limit.
        """
        B = batch
        pre0 = copy_prefix(0)
        hand_geoms0 = [g for g in range(m.ngeom) if m.geom_contype[g] == HAND_CONTYPE and m.geom(g).name.startswith(pre0)]
        G = len(hand_geoms0)
        if G == 0:
            raise SimError(f"hand {hand.name!r} has no collision geoms")
        gnames = [m.geom(g).name[len(pre0):] for g in hand_geoms0]
        hand_geoms = np.array([[m.geom(f"{copy_prefix(b)}{n}").id for n in gnames] for b in range(B)])
        flat_of_geom = np.full(m.ngeom, -1, dtype=np.int64)
        flat_of_geom[hand_geoms.ravel()] = np.arange(B * G)
        table_geom = m.geom("table").id
        is_table = np.zeros(m.ngeom, dtype=bool)
        is_table[table_geom] = True
        root_body = np.array([m.body(f"{copy_prefix(b)}{hand.root}").id for b in range(B)])
        gbody0 = m.geom_bodyid[hand_geoms0]
        geom_link = tuple(m.body(bd).name[len(pre0):] for bd in gbody0)
        fingers = [f for f, _ in hand.fingers]
        geom_finger = np.array([fingers.index(hand.finger_of(link)) if hand.finger_of(link) in fingers
                                else PALM_FINGER for link in geom_link], dtype=np.int64)
        # closing joints
        cl = hand.closing
        joint_names = tuple(c.joint for c in cl)
        J = len(cl)
        joint_ids = np.array([[m.joint(f"{copy_prefix(b)}{c.joint}").id for c in cl] for b in range(B)])
        j0 = joint_ids[0]
        speed = np.array([c.speed for c in cl], dtype=float)
        limited = m.jnt_limited[j0].astype(bool)
        lower = np.where(limited, m.jnt_range[j0, 0], 0.0)
        upper = np.where(limited, m.jnt_range[j0, 1], np.inf)
        if not np.isfinite(upper).all():
            bad = [joint_names[i] for i in np.flatnonzero(~np.isfinite(upper))]
            raise SimError(f"hand {hand.name!r}: closing joints {bad} need a closed limit for autograsp")
        finger_of_joint = [c.finger for c in cl]
        groups = list(dict.fromkeys(finger_of_joint))
        joint_group = np.array([groups.index(f) for f in finger_of_joint])
        F = len(groups)
        # moves[j, g]: geom g lies in the subtree of joint j's body
        jbody = m.jnt_bodyid[j0]
        moves = np.zeros((J, G), dtype=bool)
        for gi, bd in enumerate(gbody0):
            chain = []
            while bd > 0:
                chain.append(bd)
                bd = m.body_parentid[bd]
            moves[:, gi] = np.isin(jbody, chain)
        depth = np.array([_depth(m, bd) for bd in jbody])
        own_joint = np.full(G, -1, dtype=np.int64)
        for gi in range(G):
            js = np.flatnonzero(moves[:, gi])
            if len(js):
                own_joint[gi] = js[np.argmax(depth[js])]
        geom_group = np.where(own_joint >= 0, joint_group[np.maximum(own_joint, 0)], -1)
        return cls(
            batch=B, n_geoms=G, n_joints=J, n_fingers=F, table_geom=table_geom, hand_geoms=hand_geoms,
            flat_of_geom=flat_of_geom, is_table=is_table, root_body=root_body, geom_is_root=gbody0 == root_body[0],
            geom_link=geom_link, geom_name=tuple(gnames), finger_names=tuple(fingers), geom_finger=geom_finger,
            geom_rbound=m.geom_rbound[hand_geoms0].copy(), geom_type=m.geom_type[hand_geoms0].copy(),
            geom_size=m.geom_size[hand_geoms0].copy(), joint_names=joint_names, joint_ids=joint_ids,
            joint_qadr=m.jnt_qposadr[joint_ids], speed=speed, hinge=m.jnt_type[j0] == _HINGE, lower=lower,
            upper=upper, joint_limits=np.column_stack([lower, upper]), joint_group=joint_group,
            joint_in_group=np.eye(F, dtype=bool)[joint_group],
            joint_finger=np.array([fingers.index(f) if f in fingers else 0 for f in finger_of_joint], dtype=np.int64),
            moves=moves, moves_speed=moves * speed[:, None], own_joint=own_joint, geom_group=geom_group,
            geom_in_group=geom_group[:, None] == np.arange(F)[None, :],
            tips=_tips(m, hand, B), copy_qadr=_copy_qadr(m, B),
            mocap=np.array([m.body_mocapid[m.body(f"hand_base{b}").id] for b in range(B)]),
            part_planes=_part_planes(m, obj),
        )


def _depth(m: mujoco.MjModel, body: int) -> int:
    """Bodies between ``body`` and the world."""
    k = 0
    while body > 0:
        body = m.body_parentid[body]
        k += 1
    return k


def _tips(m: mujoco.MjModel, hand: Hand, B: int) -> tuple:
    """Per finger: its ``<finger>_tip`` sites, else the origins of its last bodies."""
    tips = []
    for f, bodies in hand.fingers:
        if mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"{copy_prefix(0)}{f}_tip") >= 0:
            tips.append(("site", frozen(np.array([m.site(f"{copy_prefix(b)}{f}_tip").id for b in range(B)]))))
        else:
            tips.append(("body", frozen(np.array([m.body(f"{copy_prefix(b)}{bodies[-1]}").id for b in range(B)]))))
    return tuple(tips)


def _copy_qadr(m: mujoco.MjModel, B: int) -> tuple:
    """Per copy: joint name without the prefix -> qpos address."""
    out = []
    for b in range(B):
        pre = copy_prefix(b)
        out.append({m.joint(i).name[len(pre):]: int(m.jnt_qposadr[i])
                    for i in range(m.njnt) if m.joint(i).name.startswith(pre)})
    return tuple(out)


def _part_planes(m: mujoco.MjModel, obj: ObjectModel) -> dict:
    """Facet planes (outward unit normal A, offset c: A x + c = 0) of each convex object piece."""
    planes = {}
    for k, part in enumerate(obj.parts):
        try:
            eq = ConvexHull(np.asarray(part, dtype=float)).equations
        except (QhullError, ValueError):
            eq = np.array([[0.0, 0.0, 1.0, 0.0]])
        planes[int(m.geom(f"object_part{k}").id)] = (frozen(eq[:, :3].copy()), frozen(eq[:, 3].copy()))
    return planes
