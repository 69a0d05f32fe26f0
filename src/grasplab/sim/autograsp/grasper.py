"""Kinematic closing for the metrics: GraspIt!'s autoGrasp on grasplab's MuJoCo hand models.

From the preshape at the grasp pose, every closing joint of every finger turns at its closing
speed (so coupled joints keep their ratio, e.g. the BarrettHand's distal = 0.344 x proximal)
while a joint stops as soon as any link it moves touches the object (or the table) within
``tolerance`` (0.1 mm), or reaches its upper limit. As on the BarrettHand's breakaway clutch, a
proximal link that touches stops its proximal joint while the distal joint closes on; a distal
link that touches stops the whole finger. Fingers close independently of each other. Nothing
is dynamic: no gravity, no forces, the object does not move.

Each step is sized by the distances MuJoCo reports (``mj_collision`` with a distance margin on
the hand geoms: exact GJK distances of separated convex pairs, EPA depths of overlapping ones):
a step moves no point of a link farther than the link's distance to the object (conservative
advancement, with a secant guess near contact), and a step that still overshoots by more than
the tolerance is taken back and halved (bisection) until the link lands within the tolerance.

The model holds the hand (the simulator's own ``Hand.build_spec``, so link shapes and joint
limits agree with the simulator), the object's convex collision pieces at the origin of the
object frame and the table plane where the object's rest pose puts it. It is compiled once per
(hand, object) in :class:`AutoGrasper` and its ``MjData`` is reused for every grasp.

Frames and units: everything in the object frame, metres, radians; quaternions w-x-y-z.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from scipy.spatial import ConvexHull, QhullError

from grasplab.errors import SimError
from grasplab.geometry import ObjectModel
from grasplab.geometry.transforms import quat_conj, quat_rotate
from grasplab.hands import Grasp, Hand

__all__ = ["AutograspParams", "AutograspResult", "AutoGrasper", "autograsp", "PALM_FINGER"]

PALM_FINGER = -1
"""Finger index of a contact on the palm (or any hand link that belongs to no finger)."""

_PREFIX = "hand/"
_CAPSULE = int(mujoco.mjtGeom.mjGEOM_CAPSULE)
_CYLINDER = int(mujoco.mjtGeom.mjGEOM_CYLINDER)
_BOX = int(mujoco.mjtGeom.mjGEOM_BOX)
_SPHERE = int(mujoco.mjtGeom.mjGEOM_SPHERE)
_HINGE = int(mujoco.mjtJoint.mjJNT_HINGE)
# A secant step toward contact (time to reach the surface at the last observed approach rate)
# may be at most this many conservative-advancement steps (distance / fastest point speed). At 4,
# a fingertip sweeping nearly parallel to the table a fraction of a millimetre above it advanced
# by ~1 mrad a step and could stop mid-air at max_iterations (3 of 900 benchmark grasps); at 16
# all 900 converge, p99 iterations 103 -> 77, and every other grasp ends within 0.02 deg.
_SECANT_CLIP = 16.0


@dataclass(frozen=True)
class AutograspParams:
    """Settings of the kinematic closing.

    Attributes:
        tolerance: [m] a link touches when its distance to the object is at most this (0.1 mm).
        margin: [m] range of the distance queries; farther links move by steps of this size.
        max_step: [rad or m] largest step of the fastest joint of a finger per iteration.
        infeasible_depth: [m] a preshape whose hand penetrates the object or the table deeper
            than this is infeasible (the simulator's ``penetration_tolerance`` default, 1 mm,
            so both call the same poses infeasible).
        table: whether the table plane is an obstacle (fingers stop on it, as in the simulator).
        max_iterations: closing iterations before giving up (the result says not converged).
    """

    tolerance: float = 1e-4
    margin: float = 0.03
    max_step: float = 0.25
    infeasible_depth: float = 1e-3
    table: bool = True
    max_iterations: int = 300

    def __post_init__(self):
        for k in ("tolerance", "margin", "max_step", "infeasible_depth"):
            v = getattr(self, k)
            if not (np.isfinite(v) and v > 0):
                raise SimError(f"AutograspParams.{k} must be > 0, got {v}")
        if self.margin <= 2 * self.tolerance:
            raise SimError("AutograspParams.margin must exceed twice the tolerance")
        if self.infeasible_depth < self.tolerance:
            raise SimError("AutograspParams.infeasible_depth must be >= tolerance")
        if isinstance(self.max_iterations, bool) or int(self.max_iterations) < 1:
            raise SimError(f"AutograspParams.max_iterations must be an integer >= 1, got {self.max_iterations!r}")


def _ro(a, dtype=np.float64) -> np.ndarray:
    a = np.array(a, dtype=dtype)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class AutograspResult:
    """One grasp closed kinematically (object frame, metres, radians).

    Attributes:
        feasible: False when the preshape already penetrates the object or the table.
        reason: "" for a feasible grasp, else "infeasible: ..." saying which link and how deep.
        joint_names: the hand's closing joints, in ``hand.closing`` order.
        joint_values: (j,) final closing-joint values [rad or m].
        joint_limits: (j, 2) (open, closed) limits of the closing joints.
        joint_finger: (j,) finger index of each closing joint (``hand.fingers`` order).
        stalled: (j,) True where the joint stopped at a contact (else at its limit).
        spread: the grasp's spread angle [rad].
        points: (n, 3) contact points on the object surface.
        normals: (n, 3) unit contact normals pointing INTO the object.
        distances: (n,) signed link-object distance of each contact [m] (negative: overlap).
        links: n body names (hand model names, no prefix) of the touching links.
        finger: (n,) finger index of each contact, ``PALM_FINGER`` (-1) for the palm.
        fingertips: (f, 3) fingertip positions (the ``<finger>_tip`` site, else the finger's
            last body origin).
        palm_position: (3,) hand-frame origin (palm-face centre).
        palm_frame: (3, 3) hand-frame axes as columns.
        table_links: body names of links resting on the table plane at the end.
        iterations: closing iterations used.
        converged: every joint stopped at a contact or a limit within ``max_iterations``.
        sample_points: (k, 3) points on the inner surfaces of the palm and the finger links,
            or None when not requested (the contact-energy samples).
        sample_normals: (k, 3) unit outward hand normals there, or None.
    """

    feasible: bool
    reason: str
    joint_names: tuple
    joint_values: np.ndarray
    joint_limits: np.ndarray
    joint_finger: np.ndarray
    stalled: np.ndarray
    spread: float
    points: np.ndarray
    normals: np.ndarray
    distances: np.ndarray
    links: tuple
    finger: np.ndarray
    fingertips: np.ndarray
    palm_position: np.ndarray
    palm_frame: np.ndarray
    table_links: tuple = ()
    iterations: int = 0
    converged: bool = True
    sample_points: np.ndarray | None = None
    sample_normals: np.ndarray | None = None

    def __post_init__(self):
        j = len(self.joint_names)
        n = len(self.links)
        for k, shape in (("joint_values", (j,)), ("joint_limits", (j, 2)), ("points", (n, 3)), ("normals", (n, 3)),
                         ("distances", (n,)), ("palm_position", (3,)), ("palm_frame", (3, 3))):
            v = _ro(getattr(self, k))
            if v.shape != shape:
                raise SimError(f"AutograspResult.{k}: expected shape {shape}, got {v.shape}")
            object.__setattr__(self, k, v)
        for k, shape in (("joint_finger", (j,)), ("finger", (n,))):
            v = _ro(getattr(self, k), np.int64)
            if v.shape != shape:
                raise SimError(f"AutograspResult.{k}: expected shape {shape}, got {v.shape}")
            object.__setattr__(self, k, v)
        st = _ro(self.stalled, bool)
        if st.shape != (j,):
            raise SimError(f"AutograspResult.stalled: expected shape ({j},), got {st.shape}")
        object.__setattr__(self, "stalled", st)
        tips = _ro(self.fingertips)
        if tips.ndim != 2 or tips.shape[1] != 3:
            raise SimError(f"AutograspResult.fingertips: expected shape (f, 3), got {tips.shape}")
        object.__setattr__(self, "fingertips", tips)
        if (self.sample_points is None) != (self.sample_normals is None):
            raise SimError("AutograspResult: sample_points and sample_normals go together")
        if self.sample_points is not None:
            sp, sn = _ro(self.sample_points), _ro(self.sample_normals)
            if sp.ndim != 2 or sp.shape[1] != 3 or sn.shape != sp.shape:
                raise SimError("AutograspResult: sample_points and sample_normals must both be (k, 3)")
            object.__setattr__(self, "sample_points", sp)
            object.__setattr__(self, "sample_normals", sn)
        object.__setattr__(self, "links", tuple(self.links))
        object.__setattr__(self, "table_links", tuple(self.table_links))

    @property
    def n_contacts(self) -> int:
        return len(self.links)

    @property
    def fingers_in_contact(self) -> np.ndarray:
        """Sorted finger indices (>= 0) with at least one contact."""
        return np.unique(self.finger[self.finger >= 0])

    def merged(self, radius: float = 0.002) -> "AutograspResult":
        """The same result with the contacts of one link that lie within ``radius`` [m] of each
        other merged into one (mean point on the object, normalised mean normal, smallest
        distance). A link touching two adjacent convex pieces of the object at their seam
        reports two nearly coincident contacts; merging them changes the wrench space by
        O(radius) and makes its hull much cheaper."""
        if self.n_contacts < 2 or radius <= 0:
            return self
        keep_p, keep_n, keep_d, keep_l, keep_f = [], [], [], [], []
        links = np.array(self.links, dtype=object)
        for link in dict.fromkeys(self.links):
            idx = np.flatnonzero(links == link)
            todo = list(idx)
            while todo:
                i = todo.pop(0)
                near = [k for k in todo if np.linalg.norm(self.points[k] - self.points[i]) <= radius]
                group = [i, *near]
                todo = [k for k in todo if k not in near]
                nn = self.normals[group].sum(axis=0)
                norm = np.linalg.norm(nn)
                keep_p.append(self.points[group].mean(axis=0))
                keep_n.append(nn / norm if norm > 1e-12 else self.normals[i])
                keep_d.append(self.distances[group].min())
                keep_l.append(link)
                keep_f.append(self.finger[i])
        return _replace(self, points=np.array(keep_p).reshape(-1, 3), normals=np.array(keep_n).reshape(-1, 3),
                        distances=np.array(keep_d), links=tuple(keep_l), finger=np.array(keep_f, dtype=np.int64))


def _replace(r: AutograspResult, **kw) -> AutograspResult:
    from dataclasses import replace

    return replace(r, **kw)


class AutoGrasper:
    """Kinematic closing of one hand on one object; compile once, close many grasps.

    The model holds ``batch`` copies of the hand (they never collide with each other), so
    :meth:`close_many` closes up to ``batch`` grasps per MuJoCo call and the per-step
    bookkeeping is one set of array operations for all of them; copies without a grasp, or
    whose grasp has finished closing, are parked far from the object.

    Attributes:
        hand, obj, params, batch: what it was built from.
        model, data: the MuJoCo model (hand copies + object pieces + table) and its reused data.

    Not thread-safe (one ``MjData``); use one per thread or process.
    """

    _PARK = 1.0e3  # [m] where idle hand copies wait, far outside every object's bounding box

    def __init__(self, hand: Hand, obj: ObjectModel, params: AutograspParams = AutograspParams(), batch: int = 16):
        if isinstance(batch, bool) or int(batch) < 1:
            raise SimError(f"AutoGrasper.batch must be an integer >= 1, got {batch!r}")
        self.hand, self.obj, self.params, self.batch = hand, obj, params, int(batch)
        spec = mujoco.MjSpec()
        spec.modelname = f"autograsp_{hand.name}_{obj.name}"
        spec.compiler.degree = False
        spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_GRAVITY)
        world = spec.worldbody
        # the table (world z = 0) seen from the object frame: x_obj = R^T (x_world - p)
        rq = np.asarray(obj.rest_quat, float)
        tpos = -quat_rotate(quat_conj(rq), np.asarray(obj.rest_pos, float))
        world.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[2.0, 2.0, 0.01], pos=tpos.tolist(),
                       quat=quat_conj(rq).tolist(), contype=1 if params.table else 0,
                       conaffinity=2 if params.table else 0)
        for k, part in enumerate(obj.parts):
            spec.add_mesh(name=f"part{k}", uservert=np.asarray(part, dtype=float).ravel().tolist())
            world.add_geom(name=f"object_part{k}", type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"part{k}",
                           contype=1, conaffinity=2)
        for b in range(self.batch):
            base = world.add_body(name=f"hand_base{b}", mocap=True, pos=[self._PARK * (b + 1), 0, self._PARK])
            hspec = hand.build_spec()
            for g in hspec.geoms:
                if g.contype == 0 and g.conaffinity == 0:
                    continue  # visual only, as in the simulator
                g.contype, g.conaffinity = 2, 1  # hand-object and hand-table only, never hand-hand
                g.margin = params.margin
                g.gap = 0.0
            spec.attach(hspec, frame=base.add_frame(), prefix=f"h{b}/")
        try:
            self.model = spec.compile()
        except Exception as exc:
            raise SimError(f"autograsp model for hand {hand.name!r} and object {obj.name!r} does not compile: {exc}") from None
        self.data = mujoco.MjData(self.model)
        self._index(self.model)
        mujoco.mj_kinematics(self.model, self.data)

    # ------------------------------------------------------------------ set-up
    def _index(self, m: mujoco.MjModel) -> None:
        hand, B = self.hand, self.batch
        self.table_geom = m.geom("table").id
        pre0 = "h0/"
        hand_geoms0 = [g for g in range(m.ngeom) if m.geom_contype[g] == 2 and m.geom(g).name.startswith(pre0)]
        G = len(hand_geoms0)
        if G == 0:
            raise SimError(f"hand {hand.name!r} has no collision geoms")
        gnames = [m.geom(g).name[len(pre0):] for g in hand_geoms0]
        self.hand_geoms = np.array([[m.geom(f"h{b}/{n}").id for n in gnames] for b in range(B)])  # (B, G)
        self.G = G
        self.gflat = np.full(m.ngeom, -1, dtype=np.int64)  # geom id -> b * G + g
        self.gflat[self.hand_geoms.ravel()] = np.arange(B * G)
        self.is_table = np.zeros(m.ngeom, dtype=bool)
        self.is_table[self.table_geom] = True
        self.root_body = np.array([m.body(f"h{b}/{hand.root}").id for b in range(B)])
        gbody0 = m.geom_bodyid[hand_geoms0]
        self.geom_is_root = gbody0 == self.root_body[0]
        self.geom_link = tuple(m.body(bd).name[len(pre0):] for bd in gbody0)
        self.geom_name = tuple(gnames)
        fingers = [f for f, _ in hand.fingers]
        self.finger_names = tuple(fingers)
        self.geom_finger = np.array([fingers.index(hand.finger_of(link)) if hand.finger_of(link) in fingers
                                     else PALM_FINGER for link in self.geom_link], dtype=np.int64)
        self.rbound = m.geom_rbound[hand_geoms0].copy()
        self.geom_type = m.geom_type[hand_geoms0].copy()
        self.geom_size = m.geom_size[hand_geoms0].copy()
        # closing joints
        cl = hand.closing
        self.joint_names = tuple(c.joint for c in cl)
        J = len(cl)
        self.J = J
        self.jnt = np.array([[m.joint(f"h{b}/{c.joint}").id for c in cl] for b in range(B)])  # (B, J)
        self.qadr = m.jnt_qposadr[self.jnt]  # (B, J)
        j0 = self.jnt[0]
        self.speed = np.array([c.speed for c in cl], dtype=float)
        self.hinge = m.jnt_type[j0] == _HINGE
        limited = m.jnt_limited[j0].astype(bool)
        self.lo = np.where(limited, m.jnt_range[j0, 0], 0.0)
        self.hi = np.where(limited, m.jnt_range[j0, 1], np.inf)
        if not np.isfinite(self.hi).all():
            bad = [self.joint_names[i] for i in np.flatnonzero(~np.isfinite(self.hi))]
            raise SimError(f"hand {hand.name!r}: closing joints {bad} need a closed limit for autograsp")
        self.joint_limits = np.column_stack([self.lo, self.hi])
        finger_of_joint = [c.finger for c in cl]
        groups = list(dict.fromkeys(finger_of_joint))
        self.jgroup = np.array([groups.index(f) for f in finger_of_joint])
        F = len(groups)
        self.F = F
        self.JG = np.eye(F, dtype=bool)[self.jgroup]  # (J, F)
        self.joint_finger = np.array([fingers.index(f) if f in fingers else 0 for f in finger_of_joint], dtype=np.int64)
        # subtree: S[j, g] = geom g moves when joint j turns
        jbody = m.jnt_bodyid[j0]
        S = np.zeros((J, G), dtype=bool)
        for gi, bd in enumerate(gbody0):
            chain = []
            while bd > 0:
                chain.append(bd)
                bd = m.body_parentid[bd]
            S[:, gi] = np.isin(jbody, chain)
        self.S = S
        self.S_speed = S * self.speed[:, None]
        depth = np.array([self._depth(m, bd) for bd in jbody])
        self.own_joint = np.full(G, -1, dtype=np.int64)
        for gi in range(G):
            js = np.flatnonzero(S[:, gi])
            if len(js):
                self.own_joint[gi] = js[np.argmax(depth[js])]
        self.geom_group = np.where(self.own_joint >= 0, self.jgroup[np.maximum(self.own_joint, 0)], -1)
        self.GG = (self.geom_group[:, None] == np.arange(F)[None, :])  # (G, F)
        # fingertips
        tips = []
        for f, bodies in hand.fingers:
            sid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"h0/{f}_tip")
            if sid >= 0:
                tips.append(("site", np.array([m.site(f"h{b}/{f}_tip").id for b in range(B)])))
            else:
                tips.append(("body", np.array([m.body(f"h{b}/{bodies[-1]}").id for b in range(B)])))
        self.tips = tips
        self.hand_qadr = []
        for b in range(B):
            qa = {}
            for i in range(m.njnt):
                name = m.joint(i).name
                if name.startswith(f"h{b}/"):
                    qa[name[len(f"h{b}/"):]] = int(m.jnt_qposadr[i])
            self.hand_qadr.append(qa)
        self.mocap = np.array([m.body_mocapid[m.body(f"hand_base{b}").id] for b in range(B)])
        # facet planes (outward unit normal A, offset c: A x + c = 0) of each convex object piece
        self.part_planes = {}
        for k, part in enumerate(self.obj.parts):
            try:
                eq = ConvexHull(np.asarray(part, dtype=float)).equations
            except (QhullError, ValueError):
                eq = np.array([[0.0, 0.0, 1.0, 0.0]])
            self.part_planes[int(m.geom(f"object_part{k}").id)] = (eq[:, :3].copy(), eq[:, 3].copy())

    @staticmethod
    def _depth(m, b) -> int:
        k = 0
        while b > 0:
            b = m.body_parentid[b]
            k += 1
        return k

    # ------------------------------------------------------------------ queries
    def _distances(self, M: float, refine: np.ndarray | None = None) -> np.ndarray:
        """Kinematics + collision at the current qpos: (B, G) smallest distance of every hand
        geom to the object or the table (M where nothing lies within the margin).

        ``mj_collision`` finds the pairs within the margin (its capsule-mesh distances can be
        wrong by millimetres, even in sign, for a capsule overlapping a thin convex piece); the
        distance of every hand-object pair whose hand geom is in ``refine`` ((B, G) bool, None
        for all) is then recomputed with ``mj_geomDistance`` (GJK/EPA), which is exact."""
        m, d = self.model, self.data
        mujoco.mj_kinematics(m, d)
        mujoco.mj_collision(m, d)
        out = np.full(self.batch * self.G, M)
        n = d.ncon
        if n:
            geom = d.contact.geom[:n]
            h1 = self.gflat[geom[:, 0]]
            h = np.where(h1 >= 0, h1, self.gflat[geom[:, 1]])
            other = np.where(h1 >= 0, geom[:, 1], geom[:, 0])
            dist = d.contact.dist[:n]
            tab = self.is_table[other]
            if tab.any():
                np.minimum.at(out, h[tab], dist[tab])
            ob = ~tab
            if refine is not None:
                ob &= refine.ravel()[h]
            if ob.any():
                pairs = np.unique(np.column_stack([h[ob], other[ob]]), axis=0)
                flat = self.hand_geoms.ravel()
                for hh, oo in pairs:
                    dd = mujoco.mj_geomDistance(m, d, int(flat[hh]), int(oo), M, None)
                    if dd < out[hh]:
                        out[hh] = dd
            if refine is not None:
                rest = ~tab & ~refine.ravel()[h]
                if rest.any():
                    np.minimum.at(out, h[rest], dist[rest])
        return out.reshape(self.batch, self.G)

    def _park(self, b: int) -> None:
        self.data.mocap_pos[self.mocap[b]] = [self._PARK * (b + 1), 0.0, self._PARK]
        self.data.mocap_quat[self.mocap[b]] = [1.0, 0.0, 0.0, 0.0]

    # ------------------------------------------------------------------ closing
    def close_grasp(self, grasp: Grasp, samples: bool = False) -> AutograspResult:
        """:meth:`close` for a :class:`~grasplab.hands.Grasp`."""
        return self.close(grasp.position, grasp.quaternion, grasp.spread, grasp.preshape, samples=samples)

    def close(self, position, quaternion, spread: float = 0.0, preshape=None, samples: bool = False) -> AutograspResult:
        """Close the hand kinematically from the preshape at one pose.

        Args:
            position: (3,) palm-face centre in the object frame [m].
            quaternion: (4,) unit w-x-y-z hand orientation in the object frame.
            spread: spread angle [rad].
            preshape: values of ``hand.preshape_joints`` or None (open).
            samples: also return points on the inner surfaces of palm and links (energy input).

        Returns:
            :class:`AutograspResult` (``feasible`` False with a reason for a penetrating
            preshape; zero contacts when the hand closes on nothing).

        Raises:
            HandError: an invalid spread or preshape for the hand.
        """
        return self.close_many([(position, quaternion, spread, preshape)], samples=samples)[0]

    def close_many(self, poses, samples: bool = False) -> list[AutograspResult]:
        """Close many grasps, ``batch`` at a time; same results as one :meth:`close` each.

        Args:
            poses: sequence of :class:`~grasplab.hands.Grasp` or of (position, quaternion,
                spread, preshape) tuples (see :meth:`close`).
            samples: also return the inner-surface sample points.

        Returns:
            One :class:`AutograspResult` per pose, in order.

        Raises:
            HandError: an invalid spread or preshape (use :meth:`close` per grasp to isolate it).
        """
        items = [(g.position, g.quaternion, g.spread, g.preshape) if isinstance(g, Grasp) else tuple(g) for g in poses]
        out: list[AutograspResult] = []
        for i in range(0, len(items), self.batch):
            out.extend(self._close_batch(items[i:i + self.batch], samples))
        return out

    def clearance(self, poses) -> np.ndarray:
        """Smallest distance of the preshaped hand to the object or the table at each pose.

        Args:
            poses: as for :meth:`close_many`.

        Returns:
            (n,) float [m], negative for a penetrating preshape, capped at ``params.margin``
            (a grasp generator moves the hand in along its approach until this is small).
        """
        items = [(g.position, g.quaternion, g.spread, g.preshape) if isinstance(g, Grasp) else tuple(g) for g in poses]
        out = np.empty(len(items))
        for i in range(0, len(items), self.batch):
            chunk = items[i:i + self.batch]
            self._place(chunk)
            out[i:i + len(chunk)] = self._distances(self.params.margin)[:len(chunk)].min(axis=1)
        return out

    def _place(self, items) -> np.ndarray:
        """Put the first len(items) hand copies at their preshaped poses, park the rest;
        returns the (B,) spreads."""
        d = self.data
        d.qpos[:] = 0.0
        spreads = np.zeros(self.batch)
        for b in range(self.batch):
            if b >= len(items):
                self._park(b)
                continue
            pos, quat, spread, preshape = items[b]
            quat = np.asarray(quat, dtype=float).reshape(4)
            qa = self.hand_qadr[b]
            for name, val in self.hand.joint_values(spread, preshape).items():
                if name not in qa:
                    raise SimError(f"hand {self.hand.name!r}: unknown joint {name!r}")
                d.qpos[qa[name]] = val
            d.mocap_pos[self.mocap[b]] = np.asarray(pos, dtype=float).reshape(3)
            d.mocap_quat[self.mocap[b]] = quat / np.linalg.norm(quat)
            spreads[b] = float(spread)
        d.qpos[self.qadr] = np.clip(d.qpos[self.qadr], self.lo, self.hi)
        return spreads

    def _close_batch(self, items, samples: bool) -> list[AutograspResult]:
        p = self.params
        tol, M = p.tolerance, p.margin
        m, d = self.model, self.data
        B, J, G, F = self.batch, self.J, self.G, self.F
        k = len(items)
        spreads = self._place(items)
        q = d.qpos[self.qadr].copy()
        dg = self._distances(M)
        # feasibility at the preshape: object and table pairs separately for the message
        infeasible = np.zeros(B, dtype=bool)
        infeasible[k:] = True  # unused copies
        reasons = [""] * B
        bad = np.flatnonzero((dg[:k].min(axis=1) < -p.infeasible_depth))
        if len(bad):
            for b in bad:
                reasons[b] = self._infeasible_reason(b, dg[b])
                infeasible[b] = True
        active = (q < self.hi - 1e-12) & ~infeasible[:, None]
        stalled = np.zeros((B, J), dtype=bool)
        cap = np.full((B, F), np.inf)  # bisection bracket: contact lies within this closing time
        tau_last = np.zeros((B, F))
        dg_prev = np.full((B, G), M)
        moved = np.zeros((B, G), dtype=bool)
        q_prev = q.copy()
        iters = np.zeros(B, dtype=np.int64)
        done = ~active.any(axis=1)
        for b in np.flatnonzero(done):
            self._park(b)
        gg = np.maximum(self.geom_group, 0)
        has_group = self.geom_group >= 0
        it = 0
        converged = np.ones(B, dtype=bool)
        while True:
            # a step that overshot (a moved link deeper than the tolerance) is taken back
            over = moved & (dg < -tol)
            if over.any():
                overF = (over.astype(np.int8) @ self.GG.astype(np.int8)) > 0  # (B, F)
                jm = overF[:, self.jgroup]
                q = np.where(jm, q_prev, q)
                cap = np.where(overF, tau_last, cap)
                tau_last = np.where(overF, 0.0, tau_last)
                gm = overF[:, gg] & has_group
                dg = np.where(gm, dg_prev, dg)
                d.qpos[self.qadr] = q
            touching = dg <= tol
            stop = ((touching.astype(np.int8) @ self.S.T.astype(np.int8)) > 0) & active
            if stop.any():
                stalled |= stop
                active &= ~stop
                stopF = (stop.astype(np.int8) @ self.JG.astype(np.int8)) > 0
                cap[stopF] = np.inf  # the finger's moving set changed: new bracket
                tau_last[stopF] = 0.0
            active &= q < self.hi - 1e-12
            now_done = ~active.any(axis=1) & ~done
            if now_done.any():
                # record the finished copies' joints and park them out of the collision queries
                for b in np.flatnonzero(now_done):
                    self._park(b)
                done |= now_done
            if done.all():
                break
            if it >= p.max_iterations:
                converged[~done] = False
                break
            it += 1
            iters[~done] += 1
            xa = d.xanchor[self.jnt]  # (B, J, 3)
            cen = d.geom_xpos[self.hand_geoms]  # (B, G, 3)
            R = np.sqrt(((cen[:, None, :, :] - xa[:, :, None, :]) ** 2).sum(axis=3)) + self.rbound
            R = np.where(self.hinge[None, :, None], R, 1.0)
            V = np.einsum("bjg,bj->bg", self.S_speed * R, active.astype(float))
            mv = V > 0
            Vs = np.where(mv, V, 1.0)
            cons = np.maximum(dg - 0.5 * tol, 0.0) / Vs
            tl = tau_last[:, gg]
            seen = (dg_prev < M) & (dg < M) & (tl > 0)
            rate = np.where(seen, (dg_prev - dg) / np.where(tl > 0, tl, 1.0), 0.0)
            sec = seen & (rate > 0)
            guess = np.where(sec, (dg - 0.5 * tol) / np.where(sec, rate, 1.0), cons)
            tau_g = np.where(mv, np.clip(guess, cons, _SECANT_CLIP * cons), np.inf)
            tau_f = np.where(self.GG[None], tau_g[:, :, None], np.inf).min(axis=1)  # (B, F)
            vmax = np.where(self.JG[None], (active * self.speed)[:, :, None], 0.0).max(axis=1)  # (B, F)
            tmax = p.max_step / np.where(vmax > 0, vmax, 1.0)
            t = np.minimum(tau_f, tmax)
            t = np.where(np.isfinite(cap), np.minimum(t, 0.5 * cap), t)
            t = np.where(vmax > 0, t, 0.0)
            q_prev = q.copy()
            dg_prev = dg
            q = np.minimum(q + np.where(active, self.speed * t[:, self.jgroup], 0.0), self.hi)
            cap = np.where(np.isfinite(cap), cap - t, cap)
            tau_last = t
            moved = mv
            d.qpos[self.qadr] = q
            dg = self._distances(M, (active.astype(np.int8) @ self.S.astype(np.int8)) > 0)
        return self._results(k, infeasible, reasons, q, stalled, spreads, iters, converged, samples, items)

    def _infeasible_reason(self, b: int, dg: np.ndarray) -> str:
        """Why copy b's preshape is infeasible, from its (G,) distances ``dg``."""
        g = int(np.argmin(dg))
        which = "the object"
        d = self.data
        n = d.ncon
        if n:
            geom = d.contact.geom[:n]
            mine = (geom == self.hand_geoms[b, g]).any(axis=1) & self.is_table[geom].any(axis=1)
            if mine.any() and abs(d.contact.dist[:n][mine].min() - dg[g]) < 1e-12:
                which = "the table plane (z < 0)"
        return (f"infeasible: {self.geom_name[g]} penetrates {which} by {-dg[g] * 1000:.1f} mm at the "
                f"preshape (more than {self.params.infeasible_depth * 1000:g} mm)")

    def _object_normal(self, obj_geom: int, point: np.ndarray) -> np.ndarray:
        """Inward normal of the object's convex piece at a surface point (its nearest facet)."""
        A, c = self.part_planes[obj_geom]
        return -A[int(np.argmax(A @ point + c))]

    def _results(self, k, infeasible, reasons, q, stalled, spreads, iters, converged, samples, items):
        m, d = self.model, self.data
        tol, M = self.params.tolerance, self.params.margin
        for b in range(k):  # un-park the real grasps at their final joints
            pos, quat = items[b][0], np.asarray(items[b][1], dtype=float).reshape(4)
            d.mocap_pos[self.mocap[b]] = np.asarray(pos, dtype=float).reshape(3)
            d.mocap_quat[self.mocap[b]] = quat / np.linalg.norm(quat)
        for b in range(k, self.batch):
            self._park(b)
        d.qpos[self.qadr] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_collision(m, d)
        per = [[] for _ in range(self.batch)]
        table_links = [[] for _ in range(self.batch)]
        n = d.ncon
        flat = self.hand_geoms.ravel()
        if n:
            geom = d.contact.geom[:n]
            h1 = self.gflat[geom[:, 0]]
            h = np.where(h1 >= 0, h1, self.gflat[geom[:, 1]])
            other = np.where(h1 >= 0, geom[:, 1], geom[:, 0])
            dist = d.contact.dist[:n]
            tab = self.is_table[other]
            for i in np.flatnonzero(tab & (dist <= tol)):
                b, g = divmod(int(h[i]), self.G)
                if b < k and not infeasible[b]:
                    table_links[b].append(self.geom_link[g])
            ft = np.zeros(6)
            for hh, oo in np.unique(np.column_stack([h[~tab], other[~tab]]), axis=0):
                b, g = divmod(int(hh), self.G)
                if b >= k or infeasible[b]:
                    continue
                # exact distance and nearest points (fromto: on geom1 = hand, then on the object)
                di = mujoco.mj_geomDistance(m, d, int(flat[hh]), int(oo), M, ft)
                if di > tol:
                    continue
                p_obj = ft[3:].copy()
                t = int(self.geom_type[g])
                if t in (_CAPSULE, _SPHERE):
                    # a capsule's contact normal runs from its axis through the contact point
                    gid = int(flat[hh])
                    c = d.geom_xpos[gid]
                    z = d.geom_xmat[gid].reshape(3, 3)[:, 2]
                    half = self.geom_size[g, 1] if t == _CAPSULE else 0.0
                    axis_pt = c + np.clip((p_obj - c) @ z, -half, half) * z
                    nv = p_obj - axis_pt
                    nn = np.linalg.norm(nv)
                    nv = nv / nn if nn > 1e-9 else self._object_normal(int(oo), p_obj)
                else:
                    nv = self._object_normal(int(oo), p_obj)
                per[b].append((p_obj, nv, di, g))
        if samples:
            SP, SN = self._samples()
        tips = np.stack([(d.site_xpos if kind == "site" else d.xpos)[ids] for kind, ids in self.tips], axis=1)
        out = []
        for b in range(k):
            c = per[b]
            gs = [x[3] for x in c]
            out.append(AutograspResult(
                feasible=not infeasible[b], reason=reasons[b], joint_names=self.joint_names,
                joint_values=q[b].copy(), joint_limits=self.joint_limits, joint_finger=self.joint_finger,
                stalled=stalled[b], spread=float(spreads[b]),
                points=np.array([x[0] for x in c]).reshape(-1, 3), normals=np.array([x[1] for x in c]).reshape(-1, 3),
                distances=np.array([x[2] for x in c], dtype=float), links=tuple(self.geom_link[g] for g in gs),
                finger=self.geom_finger[gs] if gs else np.zeros(0, np.int64), fingertips=tips[b],
                palm_position=d.xpos[self.root_body[b]].copy(),
                palm_frame=d.xmat[self.root_body[b]].reshape(3, 3).copy(),
                table_links=tuple(dict.fromkeys(table_links[b])), iterations=int(iters[b]),
                converged=bool(converged[b]),
                sample_points=SP[b] if samples and not infeasible[b] and SP is not None else None,
                sample_normals=SN[b] if samples and not infeasible[b] and SP is not None else None,
            ))
        return out

    def _samples(self):
        """(B, k, 3) points on the inner surfaces of the palm and the closing links, with
        outward normals: 5 along each capsule's (or side-on cylinder's) axis, a 3 x 3 grid on a
        box face, a disc of 7 on a face-on cylinder. The inner side is the closing direction of
        the joint that moves the link most directly, and the approach direction for the palm.
        Returns (None, None) for a hand with no sampled geom."""
        d = self.data
        B = self.batch
        approach = d.xmat[self.root_body].reshape(B, 3, 3)[:, :, 2]  # (B, 3)
        P, N = [], []
        for gi in range(self.G):
            j = self.own_joint[gi]
            if j < 0 and not self.geom_is_root[gi]:
                continue  # e.g. the BarrettHand's knuckles: no closing joint moves them
            gid = self.hand_geoms[:, gi]
            c = d.geom_xpos[gid]  # (B, 3)
            rot = d.geom_xmat[gid].reshape(B, 3, 3)
            if j < 0:
                n = approach.copy()
            else:
                jid = self.jnt[:, j]
                ax = d.xaxis[jid]
                n = np.cross(ax, c - d.xanchor[jid]) if self.hinge[j] else ax.copy()
            t = int(self.geom_type[gi])
            size = self.geom_size[gi]
            z = rot[:, :, 2]
            nz = np.einsum("bi,bi->b", n, z)
            nn0 = np.linalg.norm(n, axis=1)
            if t == _CAPSULE or (t == _CYLINDER and np.all(np.abs(nz) <= 0.7 * nn0)):
                n = n - nz[:, None] * z
                n = n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
                s = np.linspace(-0.8, 0.8, 5)[None, :, None] * size[1] * z[:, None, :]
                P.append(c[:, None, :] + s + size[0] * n[:, None, :])
                N.append(np.repeat(n[:, None, :], 5, axis=1))
            elif t == _CYLINDER:
                n = z * np.where(nz >= 0, 1.0, -1.0)[:, None]
                x, y = rot[:, :, 0], rot[:, :, 1]
                ang = np.concatenate([[0.0], np.linspace(0, 2 * np.pi, 7)[:-1]])
                rad = np.concatenate([[0.0], np.full(6, 0.6 * size[0])])
                ring = (rad * np.cos(ang))[None, :, None] * x[:, None, :] + (rad * np.sin(ang))[None, :, None] * y[:, None, :]
                P.append(c[:, None, :] + size[1] * n[:, None, :] + ring)
                N.append(np.repeat(n[:, None, :], 7, axis=1))
            elif t == _BOX:
                loc = np.einsum("bij,bi->bj", rot, n)
                kk = int(np.argmax(np.abs(loc[0])))
                nf = rot[:, :, kk] * np.sign(loc[:, kk])[:, None]
                a, bb = [i for i in range(3) if i != kk]
                u = np.linspace(-0.7, 0.7, 3)
                grid = (u[:, None, None, None] * size[a] * rot[None, :, :, a]
                        + u[None, :, None, None] * size[bb] * rot[None, :, :, bb])  # (3, 3, B, 3)
                grid = grid.reshape(9, B, 3).transpose(1, 0, 2)
                P.append(c[:, None, :] + size[kk] * nf[:, None, :] + grid)
                N.append(np.repeat(nf[:, None, :], 9, axis=1))
            elif t == _SPHERE:
                n = n / np.maximum(nn0[:, None], 1e-12)
                P.append((c + size[0] * n)[:, None, :])
                N.append(n[:, None, :])
        if not P:
            return None, None
        return np.concatenate(P, axis=1), np.concatenate(N, axis=1)


def autograsp(hand: Hand, obj: ObjectModel, grasp: Grasp, params: AutograspParams = AutograspParams(),
              samples: bool = False) -> AutograspResult:
    """Close one grasp kinematically (compiles a model each call: use :class:`AutoGrasper`
    for many grasps of one object)."""
    return AutoGrasper(hand, obj, params).close_grasp(grasp, samples=samples)
