"""MuJoCo scenes: a table, one object on a free joint, a hand on a virtual wrist.

The hand is carried by a *virtual arm*: three world-aligned slide joints (the arm's linear
motion: lift) and three hinges at the wrist centre, which sits ``wrist_offset`` behind the palm
along the approach axis (the WAM's three wrist joints). All six are driven by stiff PD
position servos with velocity feed-forward; arm and hand are gravity-compensated, as a real
arm's controller would do. The arm's base pose is set per trial (``model.body_pos``/
``body_quat``), so one compiled model serves every grasp of an object.

Contact filtering: hand geoms never collide with each other; hand-object contacts use the
hand's pad friction (hand geoms have the highest priority), object-table contacts the
object's friction.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import mujoco
import numpy as np

from grasplab.errors import SimError
from grasplab.geometry import ObjectModel
from grasplab.geometry.transforms import compose, quat_rotate
from grasplab.hands import Hand

__all__ = ["SceneParams", "Scene", "build_scene_spec", "build_scene"]

ARM_JOINTS = ("arm_x", "arm_y", "arm_z", "wrist_x", "wrist_y", "wrist_z")
_HAND_PREFIX = "hand/"
HOLD_FACTOR = 3.0
"""A closing servo resists being pushed open with up to this multiple of its force limit."""


@dataclass(frozen=True)
class SceneParams:
    """Simulation settings.

    Attributes:
        timestep: [s]. 3 ms, with a 6 ms ``contact_timeconst`` and elliptic cones at ``impratio``
            10: the labels of sampled grasps are converged there and were not at the 4 ms,
            8 ms, pyramidal setting before it (docs/protocols.md, "Contact model").
        wrist_offset: wrist centre to palm face along -approach [m] (WAM wrist to palm).
        arm_kp: slide servo stiffness [N/m]. wrist_kp: hinge servo stiffness [N m/rad].
        contact_timeconst: solref time constant of hand and object contacts [s].
        condim: contact dimensionality of hand-object contacts (3, 4 or 6); None: the hand's
            ``contact_condim`` (4 for the built-in hands).
        torsional_friction: torsional coefficient [m] when condim >= 4.
        table_friction: table's own sliding friction (object friction wins, by priority).
        cone: "pyramidal" or "elliptic". impratio: friction-to-normal impedance ratio.
        iterations: constraint solver iterations.
        control_steps: physics steps between controller updates.
        islands: let MuJoCo split the constraint problem into islands (its default). Off
            here: a scene is one hand and one object, nearly always one island, and the island
            bookkeeping cost ~4 % of every step (docs/protocols.md, with the outcome agreement).
        noslip_iterations: iterations of MuJoCo's no-slip post-solver (0: off). MuJoCo's
            friction is soft, so a contact loaded below its friction limit still slides slowly;
            a fingertip pinch creeps out of the hand (docs/protocols.md, "Friction creep").
        interpolate_setpoints: move the arm's set-points linearly over every physics step of
            a controller update instead of holding them for ``control_steps`` steps: a real
            arm controller updates at 500 Hz, and a 20 ms staircase of set-points, which the
            stiff servos follow within each update, shakes the hand far harder than the
            protocol's profile (docs/protocols.md, "Set-point staircase").
    """

    timestep: float = 0.003
    wrist_offset: float = 0.12
    arm_kp: float = 2.0e4
    wrist_kp: float = 400.0
    contact_timeconst: float = 0.006
    condim: int | None = None
    torsional_friction: float = 0.002
    table_friction: float = 0.5
    cone: str = "elliptic"
    impratio: float = 10.0
    iterations: int = 20
    control_steps: int = 5
    islands: bool = False
    noslip_iterations: int = 3
    interpolate_setpoints: bool = True

    def __post_init__(self):
        if not (0 < self.timestep <= 0.01):
            raise SimError(f"timestep must be in (0, 0.01] s, got {self.timestep}")
        if self.contact_timeconst < 2 * self.timestep:
            raise SimError("contact_timeconst must be at least twice the timestep (MuJoCo stability rule)")
        if self.condim not in (None, 3, 4, 6):
            raise SimError(f"condim must be 3, 4 or 6, got {self.condim}")
        if self.cone not in ("pyramidal", "elliptic"):
            raise SimError(f"cone must be 'pyramidal' or 'elliptic', got {self.cone!r}")
        if self.control_steps < 1 or self.iterations < 1:
            raise SimError("control_steps and iterations must be >= 1")
        if isinstance(self.noslip_iterations, bool) or int(self.noslip_iterations) != self.noslip_iterations \
                or self.noslip_iterations < 0:
            raise SimError(f"noslip_iterations must be an integer >= 0, got {self.noslip_iterations!r}")
        if self.wrist_offset < 0:
            raise SimError("wrist_offset must be >= 0 m")

    def to_dict(self) -> dict:
        return asdict(self)


def build_scene_spec(hand: Hand, obj: ObjectModel, params: SceneParams = SceneParams()) -> mujoco.MjSpec:
    """The scene as an ``MjSpec`` (arm base at the origin; :class:`Scene` places it per trial)."""
    spec = mujoco.MjSpec()
    spec.modelname = f"grasplab_{hand.name}_{obj.name}"
    spec.compiler.degree = False  # all angles in radians
    opt = spec.option
    opt.timestep = params.timestep
    opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC if params.cone == "elliptic" else mujoco.mjtCone.mjCONE_PYRAMIDAL
    opt.impratio = params.impratio
    opt.iterations = params.iterations
    opt.noslip_iterations = int(params.noslip_iterations)
    if not params.islands:
        opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_ISLAND
    spec.visual.global_.offwidth = 640
    spec.visual.global_.offheight = 480
    solref = [params.contact_timeconst, 1.0]
    world = spec.worldbody
    world.add_light(name="sun", pos=[0, 0, 1.5], dir=[0, 0, -1])
    world.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[1.0, 1.0, 0.01],
                   contype=4, conaffinity=3, friction=[params.table_friction, 0.005, 0.0001],
                   rgba=[0.75, 0.7, 0.6, 1])
    # ---- object
    body = world.add_body(name="object", pos=list(obj.rest_pos), quat=list(obj.rest_quat))
    body.add_freejoint(name="object")
    body.explicitinertial = True
    body.mass = obj.mass
    body.ipos = list(obj.com)
    i = obj.inertia
    body.fullinertia = [i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]]
    for k, part in enumerate(obj.parts):
        mname = f"object_part{k}"
        spec.add_mesh(name=mname, uservert=np.asarray(part, dtype=float).ravel().tolist())
        body.add_geom(name=mname, type=mujoco.mjtGeom.mjGEOM_MESH, meshname=mname, contype=1, conaffinity=6,
                      priority=1, friction=[obj.friction, 0.005, 0.0001], solref=solref, condim=3,
                      rgba=[0.85, 0.45, 0.2, 1], mass=0)
    # ---- virtual arm and wrist
    arm = world.add_body(name="arm", gravcomp=1.0)
    arm.add_geom(name="arm_inertia", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.01, 0, 0], mass=1.0,
                 contype=0, conaffinity=0, group=3)
    for name, axis in zip(ARM_JOINTS[:3], np.eye(3)):
        arm.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=list(axis), armature=0.5)
    wrist = arm.add_body(name="wrist", gravcomp=1.0)
    wrist.add_geom(name="wrist_inertia", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.01, 0, 0], mass=0.2,
                   contype=0, conaffinity=0, group=3)
    for name, axis in zip(ARM_JOINTS[3:], np.eye(3)):
        wrist.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_HINGE, axis=list(axis), armature=0.01)
    for name in ARM_JOINTS:
        act = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(kp=params.arm_kp if name.startswith("arm") else params.wrist_kp, dampratio=1.0)
    # ---- hand, attached at the palm (wrist_offset along the wrist's +z)
    hspec = hand.build_spec()
    for g in hspec.geoms:
        g.contype, g.conaffinity = 2, 5
        g.priority = 2
        g.friction = [hand.pad_friction, params.torsional_friction, 0.0001]
        g.condim = hand.contact_condim if params.condim is None else params.condim
        g.solref = solref
    for b in hspec.bodies:
        b.gravcomp = 1.0
    frame = wrist.add_frame(pos=[0, 0, params.wrist_offset])
    spec.attach(hspec, frame=frame, prefix=_HAND_PREFIX)
    for c in hand.closing:
        act = spec.add_actuator(name=f"close_{c.joint}", target=_HAND_PREFIX + c.joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        # kv = limit / speed: free closing runs at the commanded speed and a blocked joint pushes
        # with exactly the limit. Pushed open (negative speed) it resists harder, like the
        # non-backdrivable worm drive, up to the clamp of HOLD_FACTOR x limit. The force is
        # never clamped while closing, so the implicit integrator keeps the servo stable (a
        # clamped force is integrated explicitly and chatters on light finger links).
        act.set_to_velocity(kv=c.force_limit / c.speed)
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-HOLD_FACTOR * c.force_limit, HOLD_FACTOR * c.force_limit]
    for ts in hand.torque_switches:
        # the clutch while engaged: distal = c0 + ratio * proximal (c0 set per trial by
        # Scene.engage_switches); a contact sensor on the proximal link tells when it lets go
        eq = spec.add_equality(name=f"switch_{ts.proximal}", type=mujoco.mjtEq.mjEQ_JOINT, objtype=mujoco.mjtObj.mjOBJ_JOINT,
                               name1=_HAND_PREFIX + ts.distal, name2=_HAND_PREFIX + ts.proximal)
        eq.data[:5] = [0.0, ts.ratio, 0.0, 0.0, 0.0]
        eq.solref = solref
        spec.add_sensor(name=f"switch_contact_{ts.proximal}", type=mujoco.mjtSensor.mjSENS_CONTACT,
                        objtype=mujoco.mjtObj.mjOBJ_BODY, objname=_HAND_PREFIX + ts.link, intprm=[1, 0, 1])
    for s in hand.spread:
        act = spec.add_actuator(name=f"spread_{s.joint}", target=_HAND_PREFIX + s.joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(kp=s.stiffness, dampratio=1.0)
    # sensors the drop watch reads after every chunk, computed by MuJoCo inside mj_step:
    # hand-object and object-table contact counts, object pose relative to the palm
    palm = _HAND_PREFIX + hand.root
    obj_t, xbody_t = mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_XBODY
    found = [1, 0, 1]  # data="found" (number of matching contacts), reduce none, num 1
    spec.add_sensor(name="hand_object_contacts", type=mujoco.mjtSensor.mjSENS_CONTACT, objtype=xbody_t,
                    objname=palm, reftype=obj_t, refname="object", intprm=found)
    spec.add_sensor(name="object_table_contacts", type=mujoco.mjtSensor.mjSENS_CONTACT, objtype=obj_t,
                    objname="object", reftype=mujoco.mjtObj.mjOBJ_GEOM, refname="table", intprm=found)
    spec.add_sensor(name="object_com_in_palm", type=mujoco.mjtSensor.mjSENS_FRAMEPOS, objtype=obj_t,
                    objname="object", reftype=xbody_t, refname=palm)
    spec.add_sensor(name="object_quat_in_palm", type=mujoco.mjtSensor.mjSENS_FRAMEQUAT, objtype=xbody_t,
                    objname="object", reftype=xbody_t, refname=palm)
    # the object's velocity at its centre of mass in the world (what the shake does to it)
    spec.add_sensor(name="object_linvel", type=mujoco.mjtSensor.mjSENS_FRAMELINVEL, objtype=obj_t, objname="object")
    spec.add_sensor(name="object_angvel", type=mujoco.mjtSensor.mjSENS_FRAMEANGVEL, objtype=obj_t, objname="object")
    # the deepest of all contacts (data found + dist, reduced to the smallest distance): the
    # penetration health check reads it instead of scanning MuJoCo's contact array
    spec.add_sensor(name="deepest_contact", type=mujoco.mjtSensor.mjSENS_CONTACT, intprm=[1 | 8, 1, 1])
    # camera for renders
    world.add_camera(name="front", pos=[0.55, -0.55, 0.45], xyaxes=[0.707, 0.707, 0, -0.3, 0.3, 0.9])
    return spec


class Scene:
    """A compiled scene and the indices a protocol needs.

    Attributes:
        hand, obj, params: what it was built from.
        model, data: MuJoCo model and data (one per process; not thread-safe).
    """

    def __init__(self, hand: Hand, obj: ObjectModel, params: SceneParams = SceneParams()):
        self.hand, self.obj, self.params = hand, obj, params
        self.spec = build_scene_spec(hand, obj, params)
        try:
            self.model = self.spec.compile()
        except Exception as exc:
            raise SimError(f"scene for hand {hand.name!r} and object {obj.name!r} does not compile: {exc}") from None
        m = self.model
        self.data = mujoco.MjData(m)
        self.obj_body = m.body("object").id
        self.obj_qadr = int(m.jnt_qposadr[m.joint("object").id])
        self.obj_vadr = int(m.jnt_dofadr[m.joint("object").id])
        self.arm_body = m.body("arm").id
        self.wrist_body = m.body("wrist").id
        self.palm_body = m.body(_HAND_PREFIX + hand.root).id
        self.arm_qadr = np.array([m.jnt_qposadr[m.joint(j).id] for j in ARM_JOINTS])
        self.arm_vadr = np.array([m.jnt_dofadr[m.joint(j).id] for j in ARM_JOINTS])
        self.arm_act = np.array([m.actuator(j).id for j in ARM_JOINTS])
        kp = m.actuator_gainprm[self.arm_act, 0]
        kv = -m.actuator_biasprm[self.arm_act, 2]
        self.arm_lead = kv / kp  # velocity feed-forward: ctrl = q_des + (kv/kp) qdot_des
        self.close_act = np.array([m.actuator(f"close_{c.joint}").id for c in hand.closing])
        self.close_speed = np.array([c.speed for c in hand.closing])
        self.close_qadr = np.array([m.jnt_qposadr[m.joint(_HAND_PREFIX + c.joint).id] for c in hand.closing])
        self.close_vadr = np.array([m.jnt_dofadr[m.joint(_HAND_PREFIX + c.joint).id] for c in hand.closing])
        self.close_hi = np.array([m.jnt_range[m.joint(_HAND_PREFIX + c.joint).id][1]
                                  if m.jnt_limited[m.joint(_HAND_PREFIX + c.joint).id] else np.inf for c in hand.closing])
        self.close_jnt = np.array([m.joint(_HAND_PREFIX + c.joint).id for c in hand.closing])
        self.base_range = m.jnt_range.copy()
        self.spread_act = np.array([m.actuator(f"spread_{s.joint}").id for s in hand.spread], dtype=int)
        self.hand_geoms = np.array([g for g in range(m.ngeom) if m.geom_contype[g] == 2])
        self.obj_geoms = np.array([g for g in range(m.ngeom) if m.geom_bodyid[g] == self.obj_body])
        self.table_geom = m.geom("table").id
        self.is_hand_geom = np.zeros(m.ngeom, dtype=bool)
        self.is_hand_geom[self.hand_geoms] = True
        self.is_obj_geom = np.zeros(m.ngeom, dtype=bool)
        self.is_obj_geom[self.obj_geoms] = True
        adr = {k: int(m.sensor_adr[m.sensor(k).id]) for k in
               ("hand_object_contacts", "object_table_contacts", "object_com_in_palm", "object_quat_in_palm",
                "deepest_contact", "object_linvel", "object_angvel")}
        self.sensor_ho, self.sensor_ot = adr["hand_object_contacts"], adr["object_table_contacts"]
        self.sensor_rel_pos, self.sensor_rel_quat = adr["object_com_in_palm"], adr["object_quat_in_palm"]
        self.sensor_deep = adr["deepest_contact"]  # (number of contacts, smallest distance [m])
        # what the drop watch reads after each chunk, in one gather: contact counts, pose in the palm
        # and the object's linear and angular velocity (world, at its centre of mass)
        self.watch_sensors = np.r_[self.sensor_ho, self.sensor_ot, self.sensor_rel_pos:self.sensor_rel_pos + 3,
                                   self.sensor_rel_quat:self.sensor_rel_quat + 4,
                                   adr["object_linvel"]:adr["object_linvel"] + 3, adr["object_angvel"]:adr["object_angvel"] + 3]
        # torque switches: equality ids, the closing-actuator index of each proximal and distal
        # joint (in hand.closing order), and the proximal-link contact sensor addresses
        closing = list(hand.closing_joints)
        ts = hand.torque_switches
        self.switch_eq = np.array([m.equality(f"switch_{t.proximal}").id for t in ts], dtype=int)
        self.switch_prox = np.array([closing.index(t.proximal) for t in ts], dtype=int)
        self.switch_dist = np.array([closing.index(t.distal) for t in ts], dtype=int)
        self.switch_ratio = np.array([t.ratio for t in ts], dtype=float)
        self.switch_sensor = np.array([int(m.sensor_adr[m.sensor(f"switch_contact_{t.proximal}").id]) for t in ts], dtype=int)
        self.base_friction = m.geom_friction.copy()
        self.base_mass = float(m.body_mass[self.obj_body])
        self.base_inertia = m.body_inertia[self.obj_body].copy()
        self.hand_joint_qadr = {}
        for i in range(m.njnt):
            name = m.joint(i).name
            if name.startswith(_HAND_PREFIX):
                self.hand_joint_qadr[name[len(_HAND_PREFIX):]] = int(m.jnt_qposadr[i])

    # -------------------------------------------------------------- placement
    def place(self, obj_pos, obj_quat, hand_pos, hand_quat, joint_values: dict, spread_ctrl: np.ndarray,
              friction_scale: float = 1.0, mass_scale: float = 1.0, pad_friction: float | None = None,
              arm_offset=None) -> None:
        """Reset and place object and hand in the world (table) frame, then ``mj_forward``.

        Args:
            obj_pos, obj_quat: object frame in the world, (3,) m and (4,) w-x-y-z.
            hand_pos, hand_quat: hand frame in the world.
            joint_values: hand joint name -> value (others 0).
            spread_ctrl: targets of the spread servos, one per spread joint [rad].
            friction_scale: multiplies the hand-object (pad) friction.
            mass_scale: multiplies the object's mass and inertia.
            pad_friction: replaces the hand's pad friction before scaling.
            arm_offset: (3,) world displacement of the hand from its grasp pose [m] (the
                approach start); the arm servos start there.
        """
        m, d = self.model, self.data
        m.geom_friction[:] = self.base_friction
        m.geom_contype[self.table_geom], m.geom_conaffinity[self.table_geom] = 4, 3
        m.jnt_range[:] = self.base_range
        base = self.hand.pad_friction if pad_friction is None else pad_friction
        m.geom_friction[self.hand_geoms, 0] = base * friction_scale
        m.body_mass[self.obj_body] = self.base_mass * mass_scale
        m.body_inertia[self.obj_body] = self.base_inertia * mass_scale
        wrist_pos = np.asarray(hand_pos, float) - quat_rotate(hand_quat, [0.0, 0.0, self.params.wrist_offset])
        m.body_pos[self.arm_body] = wrist_pos
        m.body_quat[self.arm_body] = [1.0, 0.0, 0.0, 0.0]
        m.body_quat[self.wrist_body] = hand_quat
        mujoco.mj_resetData(m, d)
        d.qpos[self.obj_qadr:self.obj_qadr + 3] = obj_pos
        d.qpos[self.obj_qadr + 3:self.obj_qadr + 7] = obj_quat
        for name, val in joint_values.items():
            d.qpos[self.hand_joint_qadr[name]] = val
        d.ctrl[:] = 0.0
        if arm_offset is not None:
            d.qpos[self.arm_qadr[:3]] = arm_offset
            d.ctrl[self.arm_act[:3]] = arm_offset
        if len(self.spread_act):
            d.ctrl[self.spread_act] = spread_ctrl
        self.engage_switches()
        mujoco.mj_forward(m, d)

    _SNAPSHOT_FIELDS = ("geom_friction", "geom_contype", "geom_conaffinity", "jnt_range", "body_mass",
                        "body_inertia", "body_pos", "body_quat", "eq_data")

    def engage_switches(self) -> None:
        """Engage every torque switch at the current joint values: the clutch couples distal and
        proximal from where they are (offset c0 = distal - ratio x proximal)."""
        if not len(self.switch_eq):
            return
        m, d = self.model, self.data
        q = d.qpos[self.close_qadr]
        m.eq_data[self.switch_eq, 0] = q[self.switch_dist] - self.switch_ratio * q[self.switch_prox]
        d.eq_active[self.switch_eq] = 1

    def switch_touching(self) -> np.ndarray:
        """(n_switches,) bool: the proximal link of each torque switch touches something now."""
        return self.data.sensordata[self.switch_sensor] > 0

    def snapshot(self) -> dict:
        """Copies of the full physics state and of the model fields a trial changes
        (friction, mass, placement, ratchet limits, table flags, gravity)."""
        m, d = self.model, self.data
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        state = np.empty(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, d, state, spec)
        snap = {k: getattr(m, k).copy() for k in self._SNAPSHOT_FIELDS}
        snap["gravity"] = m.opt.gravity.copy()
        snap["state"] = state
        return snap

    def restore(self, snap: dict) -> None:
        """Put back a :meth:`snapshot` (model fields, then state, then ``mj_forward``)."""
        m, d = self.model, self.data
        for k in self._SNAPSHOT_FIELDS:
            getattr(m, k)[:] = snap[k]
        m.opt.gravity[:] = snap["gravity"]
        mujoco.mj_resetData(m, d)
        mujoco.mj_setState(m, d, snap["state"], mujoco.mjtState.mjSTATE_INTEGRATION)
        mujoco.mj_forward(m, d)

    def ratchet(self, slack: float) -> None:
        """Non-backdrivable drive: raise each closing joint's lower limit to its current value
        minus ``slack`` [rad or m], so contact forces cannot push a finger open (the
        BarrettHand's worm gears; restored by :meth:`place`)."""
        m, d = self.model, self.data
        lo = d.qpos[self.close_qadr] - slack
        m.jnt_range[self.close_jnt, 0] = np.maximum(m.jnt_range[self.close_jnt, 0], np.minimum(lo, self.close_hi))

    def remove_table(self) -> None:
        """Stop table collisions (after lifting: a drop is then judged by distance from the
        palm, and wide wrist rotations cannot strike the table)."""
        self.model.geom_contype[self.table_geom] = 0
        self.model.geom_conaffinity[self.table_geom] = 0

    def object_pose(self):
        """Object frame in the world: ((3,) m, (4,) w-x-y-z) copies."""
        q = self.data.qpos
        return q[self.obj_qadr:self.obj_qadr + 3].copy(), q[self.obj_qadr + 3:self.obj_qadr + 7].copy()

    def contacts(self):
        """Current contacts as (hand-object, hand-table, object-table) counts and the deepest
        penetration [m, >= 0] of hand-object or hand-table contacts."""
        d = self.data
        n = d.ncon
        if n == 0:
            return 0, 0, 0, 0.0
        con = d.contact  # building this wrapper is the costly part: once per call
        g1 = con.geom1[:n]
        g2 = con.geom2[:n]
        h1, h2 = self.is_hand_geom[g1], self.is_hand_geom[g2]
        o1, o2 = self.is_obj_geom[g1], self.is_obj_geom[g2]
        t1, t2 = g1 == self.table_geom, g2 == self.table_geom
        ho = (h1 & o2) | (h2 & o1)
        ht = (h1 & t2) | (h2 & t1)
        ot = (o1 & t2) | (o2 & t1)
        hand_any = ho | ht
        pen = float(max(0.0, -con.dist[:n][hand_any].min())) if hand_any.any() else 0.0
        return int(ho.sum()), int(ht.sum()), int(ot.sum()), pen

    def to_xml(self) -> str:
        """The scene as MJCF text (self-contained: meshes inline)."""
        return self.spec.to_xml()


def build_scene(hand: Hand, obj: ObjectModel, params: SceneParams = SceneParams()) -> Scene:
    """Compile a :class:`Scene`."""
    return Scene(hand, obj, params)


def hand_pose_in_world(obj: ObjectModel, grasp_pos, grasp_quat):
    """Hand pose in the world for a grasp on the object at its nominal rest pose."""
    return compose(obj.rest_pos, obj.rest_quat, grasp_pos, grasp_quat)
