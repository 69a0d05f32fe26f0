"""Varied, collision-free grasps of one object: the stand-in for the study's human designers.

goins-2016 had 22 people design grasps (power and precision, from the side, the top and along
handles and stems). :func:`sample_grasps` draws grasps of that kind at random; every
distribution is in ``SAMPLER_SETTINGS`` and described in docs/protocols.md ("Grasp sampler"):

* approach line: toward a surface point along its tilted inward normal (p = 0.6), toward the
  centre of mass from the side (0.2) or from above (0.2); a surface point is one seen from
  outside along its normal (drawn again, up to 10 times, while that ray meets the object: the
  inside walls of a hollow shell, a handle's face turned to the body);
* roll about the approach: across the object's narrowest width plus noise (p = 0.8), else
  uniform; spread: half-normal, clipped to [0, pi / 2];
* a grasp mode (``MODE_SHARES``, user-settable): ``power`` (palm walks in to the object,
  three fingers), ``precision`` (fingertips, palm off the object, three fingers, spread up to
  60 deg) or ``pinch`` (two fingers: F1 and F2 opposed at spread 90 deg, F3 folded away in the
  preshape; a hand without a third preshape joint pinches like ``precision``);
* the open hand walks in along the approach until it would first touch the object or the
  table (any collision geom, the palm included, within 0.5 mm:
  :class:`~grasplab.sim.autograsp.probe.LineProbe`), then backs off by a power or
  precision stand-off; a precision or pinch hand that the table stops first is levelled:
  straight down above the object, its finger-thumb line (a pinch: its F1-F2 line) across the
  object's narrowest horizontal extent through its middle, as people pick a flat object off a
  table (docs/objects.md, "Flat objects"), and walks in again; where that grasp is kept (near
  the object, below) it replaces the tilted one, else the tilted one stays, its fingertips on
  the table beside the object;
* kept when the preshape is collision-free (clearance >= 0.5 mm) and the palm is near the
  object (30 mm power, 90 mm precision; after a table stop, every fingertip within 30 mm); farther clear ones only fill a short set.

Everything random comes from ``np.random.default_rng(seed)``: the same object, hand, ``n``
and seed give the same grasps.
"""

from __future__ import annotations

import math

import numpy as np
import trimesh
from scipy.spatial import ConvexHull, cKDTree

from grasplab.errors import SimError
from grasplab.geometry import ObjectModel
from grasplab.geometry.transforms import quat_conj, quat_rotate
from grasplab.hands import Grasp, Hand
from grasplab.sim.autograsp import AutoGrasper

__all__ = ["MODE_SHARES", "SAMPLER_SETTINGS", "sample_grasps", "sample_grasps_by_mode"]

SAMPLER_SETTINGS = {
    "p_surface": 0.6, "p_side": 0.2, "p_top": 0.2, "surface_tilt_deg": 20.0, "side_elevation_deg": 10.0,
    "top_cone_deg": 25.0, "aim_offset_frac": 0.15, "spread_sd_rad": 0.3, "spread_range_rad": [0.0, float(np.pi / 2)],
    "p_aligned_roll": 0.8, "aligned_roll_sd_deg": 15.0, "power_standoff_m": [0.001, 0.006], "precision_standoff_m": [0.008, 0.025],
    "power_palm_reach_m": 0.03, "precision_palm_reach_m": 0.09, "table_tip_reach_m": 0.03, "start_m": 0.35, "grid_m": 0.004, "min_clearance_m": 0.0005,
}
_S = SAMPLER_SETTINGS

MODE_SHARES = {"power": 0.6, "precision": 0.25, "pinch": 0.15}
"""Default share of each grasp mode (docs/protocols.md, "Grasp sampler": why these)."""
_PRECISION_SPREAD_RAD = float(np.pi / 3)
_PINCH_SPREAD_RAD = float(np.pi / 2)
_HIDDEN_REDRAWS = 10
"""Surface points drawn again, at most, while the last one's outward normal meets the object
(the inside of a hollow shell, a handle's inner face turned to the body)."""


# The draws below work on 3-vectors as tuples of floats: a candidate costs tens of small vector
# operations, and numpy's per-call overhead on (3,) arrays cost more than MuJoCo's queries.

def _cross(a, b) -> tuple:
    """Cross product of two 3-vectors (same formula as ``np.cross``)."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _unit(a) -> tuple:
    """``a`` scaled to length 1."""
    n = math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
    return (a[0] / n, a[1] / n, a[2] / n)


def _perp(a) -> tuple:
    """A unit vector perpendicular to unit ``a``."""
    return _unit(_cross(a, (1.0, 0.0, 0.0) if abs(a[0]) < 0.9 else (0.0, 1.0, 0.0)))


def _tilt(a, max_deg: float, rng: np.random.Generator) -> tuple:
    """``a`` tilted by an angle uniform in solid angle within ``max_deg``, random azimuth."""
    c = rng.uniform(math.cos(math.radians(max_deg)), 1.0)
    s = math.sqrt(max(0.0, 1.0 - c * c))
    phi = rng.uniform(0.0, 2 * np.pi)
    u = _perp(a)
    v = _cross(a, u)
    cp, sp = s * math.cos(phi), s * math.sin(phi)
    return _unit(tuple(c * a[i] + cp * u[i] + sp * v[i] for i in range(3)))


def _quat(a, roll: float) -> np.ndarray:
    """w-x-y-z quaternion (w >= 0) of a hand frame whose z is ``a``, x rolled by ``roll`` about it."""
    u = _perp(a)
    v = _cross(a, u)
    cr, sr = math.cos(roll), math.sin(roll)
    x = tuple(cr * u[i] + sr * v[i] for i in range(3))
    y = _cross(a, x)
    return _frame_quat(x, y, a)


def _frame_quat(x, y, z) -> np.ndarray:
    """Unit w-x-y-z quaternion (w >= 0) of the rotation whose columns are the orthonormal
    ``x``, ``y``, ``z`` (Shepperd's method: the largest of w, x, y, z is found first)."""
    r00, r11, r22 = x[0], y[1], z[2]
    tr = r00 + r11 + r22
    if tr >= max(r00, r11, r22):
        s = 2.0 * math.sqrt(1.0 + tr)
        q = (0.25 * s, (y[2] - z[1]) / s, (z[0] - x[2]) / s, (x[1] - y[0]) / s)
    elif r00 >= r11 and r00 >= r22:
        s = 2.0 * math.sqrt(1.0 + r00 - r11 - r22)
        q = ((y[2] - z[1]) / s, 0.25 * s, (y[0] + x[1]) / s, (z[0] + x[2]) / s)
    elif r11 >= r22:
        s = 2.0 * math.sqrt(1.0 + r11 - r00 - r22)
        q = ((z[0] - x[2]) / s, (y[0] + x[1]) / s, 0.25 * s, (z[1] + y[2]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + r22 - r00 - r11)
        q = ((x[1] - y[0]) / s, (z[0] + x[2]) / s, (z[1] + y[2]) / s, 0.25 * s)
    q = np.array(q)
    q /= math.sqrt(float(q @ q))
    return q if q[0] >= 0 else -q


_ROLLS = np.linspace(0.0, np.pi, 18, endpoint=False)
_COS_ROLLS, _SIN_ROLLS = np.cos(_ROLLS)[:, None], np.sin(_ROLLS)[:, None]


class _Lines:
    """The approach lines of one object: what every draw needs, computed once.

    ``trimesh.sample.sample_surface``'s draw for one point (a fresh generator from the seed,
    the face by area, the point by triangle point picking), without rebuilding its triangle
    arrays for every candidate; the object's principal axes, size and vertices.
    """

    def __init__(self, obj: ObjectModel, mesh: trimesh.Trimesh, up):
        normals = np.asarray(mesh.face_normals)
        if mesh.is_watertight and mesh.volume < 0:
            normals = -normals
        self.normals = normals
        v = np.asarray(mesh.vertices)
        f = np.asarray(mesh.faces)
        self.cum_area = np.cumsum(mesh.area_faces)
        self.origins = v[f[:, 0]]
        self.edges = v[f[:, 1:]] - self.origins[:, None, :]  # (F, 2, 3)
        self.vertices = np.asarray(obj.vertices)
        self.com = np.asarray(obj.com, dtype=float)
        self.axes = obj.principal_axes
        self.size = float(np.asarray(obj.extents).max())
        self.up = tuple(float(c) for c in up)
        self.h = _perp(self.up)
        self.k = _cross(self.up, self.h)
        self._level = None
        self.convex = bool(mesh.is_convex)  # every point of a convex surface is seen from outside
        self._hull = None

    def surface_point(self, seed: int) -> tuple[np.ndarray, int]:
        """(point (3,), face index) of ``sample_surface(mesh, 1, seed=seed)``."""
        draw = np.random.default_rng(seed).random
        face = int(np.searchsorted(self.cum_area, draw(1) * self.cum_area[-1])[0])
        r1, r2 = draw(2).tolist()
        if r1 + r2 > 1.0:
            r1, r2 = abs(r1 - 1.0), abs(r2 - 1.0)
        e = self.edges[face]
        return e[0] * r1 + e[1] * r2 + self.origins[face], face

    def draw(self, rng: np.random.Generator) -> tuple[np.ndarray, tuple, str]:
        """(aim point (3,), unit approach direction, kind) of one candidate."""
        r = rng.uniform()
        if r < _S["p_surface"]:
            pt, face = self.surface_point(int(rng.integers(2**31)))
            for _ in range(0 if self.convex else _HIDDEN_REDRAWS):  # people aim at what they see from outside
                if not self.hidden(pt, self.normals[face]):
                    break
                pt, face = self.surface_point(int(rng.integers(2**31)))
            return pt, _tilt(tuple((-self.normals[face]).tolist()), _S["surface_tilt_deg"], rng), "surface"
        offs = rng.normal(0.0, _S["aim_offset_frac"], 3) * self.size
        aim = self.com + self.axes @ offs
        if r < _S["p_surface"] + _S["p_side"]:
            phi = rng.uniform(0.0, 2 * np.pi)
            el = math.radians(rng.uniform(-_S["side_elevation_deg"], _S["side_elevation_deg"]))
            ce, cp, sp, se = math.cos(el), math.cos(phi), math.sin(phi), math.sin(el)
            out = tuple(ce * (cp * self.h[i] + sp * self.k[i]) + se * self.up[i] for i in range(3))  # toward the hand
            return aim, tuple(-c for c in _unit(out)), "side"
        return aim, _tilt(tuple(-c for c in self.up), _S["top_cone_deg"], rng), "top"

    def level_line(self) -> tuple[np.ndarray, tuple, float]:
        """(aim (3,), approach, roll) of a hand straight above the object, level, its y axis
        (the BarrettHand's finger-thumb direction) across the object's narrowest horizontal
        extent; the aim lies midway across that extent, level with the centre of mass.

        The narrowest extent is the smallest width of the object's footprint seen from above:
        that of its 2-D convex hull, found at one of the hull's edge normals (rotating
        calipers), not on a grid of rolls: a CD case leaves a pinch 2.6 mm on each side.
        Computed once per object.
        """
        if self._level is None:
            basis = np.array([self.h, self.k])  # (2, 3): horizontal axes
            flat = self.vertices @ basis.T
            hull = flat[ConvexHull(flat).vertices]
            edges = np.roll(hull, -1, axis=0) - hull
            normals = np.column_stack([-edges[:, 1], edges[:, 0]])
            normals /= np.linalg.norm(normals, axis=1)[:, None]
            proj = hull @ normals.T  # (hull points, edges)
            widths = proj.max(axis=0) - proj.min(axis=0)
            j = int(np.argmin(widths))
            across = normals[j] @ basis  # 3-D horizontal unit vector
            mid = 0.5 * (proj[:, j].max() + proj[:, j].min())
            aim = self.com + (mid - float(self.com @ across)) * across
            a = tuple(-c for c in self.up)
            u, v = _perp(a), _cross(a, _perp(a))
            # hand y = cos(roll) v - sin(roll) u (the frame of _quat) set to ``across``
            roll = math.atan2(-float(np.dot(across, u)), float(np.dot(across, v)))
            self._level = (aim, a, roll)
        return self._level

    def hidden(self, pt: np.ndarray, n: np.ndarray) -> bool:
        """Whether the ray from surface point ``pt`` along its outward normal ``n`` meets the
        object again. A point on a face of the convex hull whose normal leaves that face is
        seen at once (the ray leaves the hull); only the others cost a ray cast."""
        if self._hull is None:
            self._hull = ConvexHull(self.vertices).equations
        on_hull = np.abs(self._hull[:, :3] @ pt + self._hull[:, 3]) < 1e-7
        if (on_hull & (self._hull[:, :3] @ n > 0.0)).any():
            return False
        return self._ray_hits(pt + 1e-4 * n, n)

    def _ray_hits(self, p: np.ndarray, d: np.ndarray) -> bool:
        """Whether the ray p + t d, t > 0, meets a face of the mesh (Moller-Trumbore over all faces)."""
        e1, e2 = self.edges[:, 0], self.edges[:, 1]
        pv = np.cross(d, e2)
        det = np.einsum("ij,ij->i", e1, pv)
        ok = np.abs(det) > 1e-12
        inv = np.divide(1.0, det, out=np.zeros_like(det), where=ok)
        tv = p - self.origins
        u = np.einsum("ij,ij->i", tv, pv) * inv
        qv = np.cross(tv, e1)
        w = (qv @ d) * inv
        t = np.einsum("ij,ij->i", e2, qv) * inv
        return bool((ok & (u >= 0) & (w >= 0) & (u + w <= 1) & (t > 1e-9)).any())

    def narrow_roll(self, a) -> float:
        """Roll about ``a`` that puts the hand's y axis (finger-thumb direction of the
        BarrettHand) across the object's narrowest width seen along ``a``."""
        u = np.array(_perp(a))
        v = np.array(_cross(a, u))
        ys = _COS_ROLLS * v - _SIN_ROLLS * u  # hand y = cos(roll) v - sin(roll) u, the frame of _quat
        proj = self.vertices @ ys.T
        width = proj.max(axis=0) - proj.min(axis=0)
        return float(_ROLLS[int(np.argmin(width))])


_VOUCH_SLACK_M = 1e-5
"""[m] kept off a clear pose's distance before it vouches for the poses after it (GJK's distance
tolerance is 1e-6 m)."""


def _first_blocked(clear_at, ds: np.ndarray) -> int | None:
    """Index of the first of ``ds`` (distances from the aim, descending) where the hand is
    blocked (clearance < ``min_clearance_m``), None if it is clear at all of them.

    A pose with clearance c vouches for every later one at most ``c - min_clearance_m`` nearer
    (moving the rigid hand by t changes its distance to anything by at most t: conservative
    advancement), so only the first pose not vouched for is queried next. The answer is the
    one testing every pose would give.
    """
    need = _S["min_clearance_m"]
    i = 0
    while i < ds.size:
        c = clear_at(ds[i])
        if c < need:
            return i
        i = max(i + 1, int(np.searchsorted(-ds, -(ds[i] - (c - need - _VOUCH_SLACK_M)), side="right")))
    return None


def _walk_in(probe, grid: np.ndarray) -> float | None:
    """Distance from the aim [m] where the hand, moved in along the probe's line over ``grid``
    (distances from the aim, descending, 4 mm apart), would first touch the object or the
    table, to 0.5 mm: the last clear point before the first blocked one.

    None if the hand is blocked at the first grid point or never touches. The first blocked
    grid point is found by conservative advancement (:func:`_first_blocked`), then the 4 mm
    before it in 0.5 mm steps the same way.
    """
    reach = float(grid[0] - grid[-1])

    def clear_at(t):
        return probe.clearance(t, reach)

    k = _first_blocked(clear_at, grid)
    if k is None or k == 0:
        return None
    far, near = grid[k - 1], grid[k]
    sub = np.linspace(far, near, 9)[1:-1]  # 0.5 mm apart
    j = _first_blocked(clear_at, sub)
    if j is not None:
        return float(([far] + list(sub))[j])  # the last clear point before the first blocked
    return float(sub[-1])


def _mode_quotas(modes, n: int) -> dict[str, int]:
    """Grasps per mode for ``n`` grasps: the shares of a {mode: share} mapping (checked), rounded
    by largest remainder so that they sum to ``n``."""
    modes = MODE_SHARES if modes is None else dict(modes)
    bad = [k for k in modes if k not in MODE_SHARES]
    if bad:
        raise SimError(f"sample_grasps: unknown grasp mode(s) {bad}; valid: {', '.join(MODE_SHARES)}")
    w = np.array([float(v) for v in modes.values()])
    if not (np.all(np.isfinite(w)) and np.all(w >= 0) and w.sum() > 0):
        raise SimError(f"sample_grasps: mode shares must be >= 0 with a positive sum, got {modes}")
    exact = w / w.sum() * n
    quota = np.floor(exact).astype(int)
    for k in np.argsort(-(exact - quota), kind="stable")[:n - int(quota.sum())]:
        quota[k] += 1
    return dict(zip(modes, quota.tolist()))


def _pick_mode(quota: dict, found: dict, u: float) -> str:
    """The mode of a candidate, from a uniform draw ``u``: among those whose quota is not yet
    met, by their share of what is left, so that the modes' shares in the set are the ones
    asked for however often each succeeds."""
    left = [float(quota[k] - found[k]) for k in quota]
    total = sum(left)
    cum, k = 0.0, 0
    for x in left:
        cum += x / total
        k += cum <= u
    return list(quota)[min(k, len(left) - 1)]


def _pinch_preshape(hand: Hand):
    """Preshape of a two-finger pinch: the third preshape joint (the BarrettHand's F3) folded to
    its closed limit, the others open; None for a hand without three preshape joints."""
    if len(hand.preshape_joints) != 3:
        return None
    return [0.0, 0.0, float(hand.kinematics().joint_range(hand.preshape_joints[2])[1])]


def sample_grasps(obj: ObjectModel, hand: Hand, n: int, *, seed: int, max_tries: int | None = None,
                  grasper: AutoGrasper | None = None, modes: dict | None = None) -> list[Grasp]:
    """``n`` varied grasps of ``obj`` whose preshapes are collision-free.

    Args:
        obj: the object (grasps are in its frame, metres).
        hand: the hand (spread drawn within ``hand.spread_range`` clipped to [0, pi / 2]).
        n: number of grasps.
        seed: seed of every draw.
        max_tries: candidates drawn before giving up (default ``40 * n + 100``).
        grasper: a prebuilt :class:`AutoGrasper` for (hand, obj), else one is built.
        modes: {mode: share} over ``power``, ``precision``, ``pinch`` (default
            :data:`MODE_SHARES`); shares are normalised.

    Returns:
        ``n`` grasps with ids ``<object>-<k>`` (k = 0..n-1), preshape None (open) except for
        pinches (the third finger folded).

    Raises:
        SimError: fewer than ``n`` collision-free grasps in ``max_tries`` candidates, or bad
            ``modes``.
    """
    return sample_grasps_by_mode(obj, hand, n, seed=seed, max_tries=max_tries, grasper=grasper, modes=modes)[0]


def sample_grasps_by_mode(obj: ObjectModel, hand: Hand, n: int, *, seed: int, max_tries: int | None = None,
                          grasper: AutoGrasper | None = None, modes: dict | None = None) -> tuple[list[Grasp], list[str]]:
    """:func:`sample_grasps` and the mode each grasp was drawn in (same grasps, same order)."""
    if isinstance(n, bool) or int(n) < 0:
        raise SimError(f"sample_grasps: n must be an integer >= 0, got {n!r}")
    n = int(n)
    quota = _mode_quotas(modes, n)
    found = dict.fromkeys(quota, 0)
    pinch_pre = _pinch_preshape(hand)
    rng = np.random.default_rng(seed)
    ag = grasper if grasper is not None else AutoGrasper(hand, obj)
    mesh = obj.mesh
    up = quat_rotate(quat_conj(np.asarray(obj.rest_quat, float)), np.array([0.0, 0.0, 1.0]))
    lines = _Lines(obj, mesh, up)
    lo, hi = hand.spread_range if hand.spread else (0.0, 0.0)
    s_lo, s_hi = max(lo, _S["spread_range_rad"][0]), min(hi, _S["spread_range_rad"][1])
    tree = cKDTree(np.asarray(trimesh.sample.sample_surface(mesh, 4000, seed=int(rng.integers(2**31)))[0]))
    grid = np.arange(_S["start_m"], -0.05, -_S["grid_m"])
    margin = ag.params.margin  # clearances are capped there, as AutoGrasper.clearance caps them
    tries = 40 * n + 100 if max_tries is None else int(max_tries)
    out: list[tuple] = []
    far_ones: list[tuple] = []
    for _ in range(tries):
        if len(out) >= n:
            break
        aim, a, _kind = lines.draw(rng)
        if rng.uniform() < _S["p_aligned_roll"]:
            roll = lines.narrow_roll(a) + math.radians(rng.normal(0.0, _S["aligned_roll_sd_deg"]))
        else:
            roll = rng.uniform(0.0, 2 * np.pi)
        mode = _pick_mode(quota, found, rng.uniform())
        pre = None
        if mode == "power":
            spread = min(max(abs(rng.normal(0.0, _S["spread_sd_rad"])), s_lo), s_hi) if s_hi > s_lo else float(lo)
        elif mode == "pinch" and pinch_pre is not None:
            spread, pre = float(np.clip(_PINCH_SPREAD_RAD, lo, hi)), pinch_pre
            roll += np.pi / 2  # F1 and F2 now oppose along the hand's x, not its y
        else:
            spread = float(rng.uniform(s_lo, min(s_hi, _PRECISION_SPREAD_RAD))) if s_hi > s_lo else float(lo)
        q = _quat(a, roll)
        a = np.array(a)
        power = mode == "power"
        rng_so = _S["power_standoff_m"] if power else _S["precision_standoff_m"]
        standoff = float(rng.uniform(*rng_so))
        probe = ag.line_probe(aim, q, spread, pre, a)
        far = _walk_in(probe, grid)
        if far is None:
            continue  # blocked from the start (e.g. under the table) or never touching
        on_table = not power and _table_stopped(probe, far, margin)
        placed = _settle(probe, aim, a, far, on_table, standoff, pre, tree, margin, power)
        if on_table:
            # a hand picking a flat object off the table comes from straight above, level,
            # and spans its narrowest side (docs/objects.md, "Flat objects"): walk in again
            # that way; the levelled grasp replaces the tilted one where it is kept
            l_aim, l_a, roll = lines.level_line()
            if pre is not None:
                roll += np.pi / 2  # the pinch's F1-F2 line (hand x) across the narrowest side
            l_q, l_a = _quat(l_a, roll), np.array(l_a)
            l_probe = ag.line_probe(l_aim, l_q, spread, pre, l_a)
            l_far = _walk_in(l_probe, grid)
            if l_far is not None:
                level = _settle(l_probe, l_aim, l_a, l_far, _table_stopped(l_probe, l_far, margin), standoff,
                                pre, tree, margin, power)
                if level is not None and level[1] <= level[2]:
                    placed, q = level, l_q
        if placed is None:
            continue  # the stand-off pose is not clear
        pos, gap, reach = placed
        if gap > reach:
            far_ones.append((gap, len(far_ones), pos, q, spread, pre, mode))  # fingertips met it first: a fallback
            continue
        out.append((pos, q, spread, pre, mode))
        found[mode] += 1
    if len(out) < n:  # fill up with the fallbacks whose palms came closest
        out += [t[2:] for t in sorted(far_ones, key=lambda t: t[:2])[:n - len(out)]]
    if len(out) < n:
        raise SimError(f"sample_grasps: found only {len(out)} of {n} collision-free grasps of {obj.name!r} "
                       f"in {tries} candidates")
    grasps = [Grasp(id=f"{obj.name}-{k}", object=obj.name, position=p, quaternion=q, spread=s, preshape=pre)
              for k, (p, q, s, pre, _m) in enumerate(out)]
    return grasps, [t[4] for t in out]


def _settle(probe, aim, a, far: float, on_table: bool, standoff: float, pre, tree: cKDTree, margin: float,
            power: bool) -> tuple | None:
    """(palm position, gap [m], reach [m]) of a hand whose walk-in along ``probe``'s line stopped
    at ``far``; None when its stand-off pose is not clear. The grasp is kept near the object
    when gap <= reach."""
    if on_table:
        # fingertips rest on the table beside the object: the distance that counts is the
        # fingertips' (the palm of a hand picking a flat object stays high above it)
        gap = _tip_gap(probe, tree, far, folded=2 if pre is not None else None)
        return aim - far * a, gap, _S["table_tip_reach_m"]
    if probe.clearance(far + standoff, margin) < _S["min_clearance_m"]:
        return None
    pos = aim - far * a - standoff * a  # the arithmetic of the tilted grasps before the levelled rule
    reach = _S["power_palm_reach_m"] if power else _S["precision_palm_reach_m"]
    return pos, float(tree.query(pos)[0]), reach


def _table_stopped(probe, far: float, margin: float) -> bool:
    """True when the table, not the object, is what stopped the walk-in at ``far``."""
    gap_obj, gap_table = (min(x, margin) for x in probe.distances(far, margin))
    return gap_table <= min(gap_obj, gap_table) + 1e-9


def _tip_gap(probe, tree: cKDTree, far: float, folded: int | None = None) -> float:
    """Largest distance [m] of a fingertip of the preshaped hand, ``far`` along the probe's
    line, to the object's surface samples (the fingertips must all be near the object),
    leaving out finger ``folded`` (folded away by a pinch preshape)."""
    tips = probe.fingertips(far)
    if folded is not None:
        tips = np.delete(tips, folded, axis=0)
    return float(tree.query(tips)[0].max())
