"""The grasp sampler's walk-in and its guarantees, checked against MuJoCo's own queries at real
placements of the hand (kinematics per pose) and against the table plane's geometry."""

import dataclasses

import mujoco
import numpy as np
import pytest
import trimesh

from grasplab.geometry import builtin_object
from grasplab.geometry.transforms import mat_to_quat, quat_conj, quat_rotate
from grasplab.grasps import sample_grasps
from grasplab.grasps import sampler as S
from grasplab.hands import barrett_hand
from grasplab.sim.autograsp import AutoGrasper

MIN = S.SAMPLER_SETTINGS["min_clearance_m"]


@pytest.fixture(scope="module")
def hand():
    return barrett_hand()


@pytest.fixture(scope="module")
def graspers(hand):
    cache = {}

    def get(name):
        if name not in cache:
            obj = builtin_object(name)
            cache[name] = (obj, AutoGrasper(hand, obj))
        return cache[name]
    return get


def _place(ag, pose):
    """Put hand copy 0 at ``pose`` with MuJoCo's own kinematics (via ``AutoGrasper.clearance``)
    and return that clearance: ``mj_collision``'s pairs, refined by ``mj_geomDistance``."""
    return float(ag.clearance([pose])[0])


def _pair_distances(ag, far: float = 1.0) -> tuple[float, float, float]:
    """(object, table, palm-only) smallest ``mj_geomDistance`` over every pair of copy 0's hand
    geoms with the object pieces and the table, at copy 0's current placement."""
    m, d, ix = ag.model, ag.data, ag.index
    objects = sorted(ix.part_planes)
    geoms = [int(g) for g in ix.hand_geoms[0]]
    obj = min(mujoco.mj_geomDistance(m, d, g, int(o), far, None) for g in geoms for o in objects)
    tab = min(mujoco.mj_geomDistance(m, d, g, ix.table_geom, far, None) for g in geoms)
    palm = [g for g, root in zip(geoms, ix.geom_is_root) if root]
    pal = min(mujoco.mj_geomDistance(m, d, g, int(o), far, None) for g in palm for o in [*objects, ix.table_geom])
    return obj, tab, pal


def _table_gap_by_geometry(ag) -> float:
    """Lowest point of copy 0's collision geoms above the table plane [m], from the geoms'
    shapes alone (no collision function)."""
    m, d, ix = ag.model, ag.data, ag.index
    n = d.geom_xmat[ix.table_geom].reshape(3, 3)[:, 2]
    p0 = d.geom_xpos[ix.table_geom]
    low = np.inf
    for g in ix.hand_geoms[0]:
        c, R, size, typ = d.geom_xpos[g], d.geom_xmat[g].reshape(3, 3), m.geom_size[g], m.geom_type[g]
        h = float((c - p0) @ n)
        zn = abs(float(R[:, 2] @ n))
        if typ == mujoco.mjtGeom.mjGEOM_SPHERE:
            low = min(low, h - size[0])
        elif typ == mujoco.mjtGeom.mjGEOM_CAPSULE:
            low = min(low, h - size[1] * zn - size[0])
        elif typ == mujoco.mjtGeom.mjGEOM_CYLINDER:
            low = min(low, h - size[1] * zn - size[0] * np.sqrt(max(0.0, 1.0 - zn * zn)))
        elif typ == mujoco.mjtGeom.mjGEOM_BOX:
            low = min(low, h - float(np.abs(R.T @ n) @ size))
        else:
            pytest.fail(f"geom type {typ} of {m.geom(g).name} has no analytic table distance here")
    return low


@pytest.mark.parametrize("name", ["soap_dispenser", "martini_glass", "cd_case"])
def test_sampled_grasps_clear_object_table_and_palm(hand, graspers, name):
    """Every kept preshape is >= 0.5 mm from the object and the table for every hand geom, the
    palm included (``mj_collision`` never reports the palm: it hangs from a mocap body). The
    sampler of revision eb7113c, which walked in by ``AutoGrasper.clearance``, kept 4 and 3
    of these 40 with the palm up to 27 and 17 mm deep in the soap dispenser and the martini glass
    or the table."""
    obj, ag = graspers(name)
    grasps = sample_grasps(obj, hand, 40, seed=0, grasper=ag)
    assert len(grasps) == 40
    for g in grasps:
        pose = (g.position, g.quaternion, g.spread, g.preshape)
        assert _place(ag, pose) >= MIN, g.id
        o, t, _ = _pair_distances(ag)
        assert min(o, t) >= MIN, (g.id, o, t)
        assert _table_gap_by_geometry(ag) >= MIN - 1e-9, g.id


def _candidates(obj, k: int, seed: int):
    """``k`` approach lines and poses drawn the sampler's way (its own draws)."""
    rng = np.random.default_rng(seed)
    up = quat_rotate(quat_conj(np.asarray(obj.rest_quat, float)), np.array([0.0, 0.0, 1.0]))
    lines = S._Lines(obj, obj.mesh, up)
    out = []
    for i in range(k):
        aim, a, _ = lines.draw(rng)
        roll = lines.narrow_roll(a) if i % 2 else rng.uniform(0.0, 2 * np.pi)
        pre = [0.0, 0.0, 2.4] if i % 3 == 2 else None
        out.append((aim, np.array(a), S._quat(a, roll), float(rng.uniform(0.0, 1.2)), pre))
    return out


@pytest.mark.parametrize("name", ["soda_can", "cd_case"])
def test_walk_in_stops_where_testing_every_grid_point_with_mujoco_does(graspers, name):
    """The probe's conservative advancement finds the same stop as placing the hand at every
    grid point (and every 0.5 mm point before the first blocked one) with MuJoCo's kinematics
    and asking every pair's distance."""
    obj, ag = graspers(name)
    grid = np.arange(S._S["start_m"], -0.05, -S._S["grid_m"])
    stops = 0
    for aim, a, q, spread, pre in _candidates(obj, 12, seed=5):
        def clear(ds):
            out = []
            for dist in ds:
                _place(ag, (aim - dist * a, q, spread, pre))
                out.append(min(_pair_distances(ag)[:2]))
            return np.array(out) >= MIN
        ok = clear(grid)
        blocked = np.flatnonzero(~ok)
        if blocked.size == 0 or blocked[0] == 0:
            want = None
        else:
            k = blocked[0]
            sub = np.linspace(grid[k - 1], grid[k], 9)[1:-1]
            fine = clear(sub)
            want = float(([grid[k - 1]] + list(sub))[int(np.argmin(fine))] if not fine.all() else sub[-1])
        got = S._walk_in(ag.line_probe(aim, q, spread, pre, a), grid)
        assert (got is None) == (want is None) and (want is None or got == pytest.approx(want, abs=1e-12)), \
            (got, want)
        stops += want is not None
    assert stops >= 6  # most lines reach the object or the table


def test_probe_distances_are_mujocos_at_a_real_placement(graspers):
    """At any t the probe's distances are those of the hand placed there by MuJoCo's
    kinematics: AutoGrasper.clearance's wherever the palm is not the nearest geom."""
    obj, ag = graspers("soda_can")
    margin = ag.params.margin
    rng = np.random.default_rng(8)
    for aim, a, q, spread, pre in _candidates(obj, 6, seed=9):
        for t in rng.uniform(-0.02, 0.3, 5):
            probe = ag.line_probe(aim, q, spread, pre, a)
            po, pt = probe.distances(t, 0.5)
            pc = probe.clearance(t, margin)
            ac = _place(ag, (aim - t * a, q, spread, pre))
            o, tab, palm = _pair_distances(ag, 0.5)
            assert po == pytest.approx(o, abs=1e-12) and pt == pytest.approx(tab, abs=1e-12)
            assert pc == pytest.approx(min(o, tab, margin), abs=1e-12)
            assert pc == pytest.approx(min(ac, palm, margin), abs=1e-12)


def test_first_blocked_equals_testing_every_point():
    """Conservative advancement over a descending grid gives the first index a full scan gives,
    for random 1-Lipschitz clearances, and queries fewer points."""
    rng = np.random.default_rng(0)
    ds = np.arange(0.35, -0.05, -0.004)
    saved = 0
    for _ in range(300):
        centres = rng.uniform(-0.1, 0.4, rng.integers(1, 4))
        offsets = rng.uniform(-0.01, 0.05, centres.size)
        calls = []

        def f(t):
            calls.append(t)
            return float(np.min(np.abs(t - centres) + offsets))
        full = np.array([float(np.min(np.abs(t - centres) + offsets)) for t in ds]) < MIN
        want = int(np.argmax(full)) if full.any() else None
        assert S._first_blocked(f, ds) == want
        saved += ds.size - len(calls)
    assert saved > 0


def test_draws_match_their_references():
    """The sampler's own surface draw is trimesh's for the same seed; its frame quaternion is
    the rotation's (w >= 0)."""
    obj = builtin_object("pitcher")
    mesh = obj.mesh
    lines = S._Lines(obj, mesh, np.array([0.0, 0.0, 1.0]))
    for seed in range(50):
        pt, face = lines.surface_point(seed)
        ref, ref_face = trimesh.sample.sample_surface(mesh, 1, seed=seed)
        assert face == int(ref_face[0]) and np.array_equal(pt, ref[0])
    rng = np.random.default_rng(1)
    for _ in range(200):
        a = S._unit(tuple(rng.normal(size=3)))
        roll = rng.uniform(-4.0, 4.0)
        u = np.array(S._perp(a))
        v = np.cross(a, u)
        x = np.cos(roll) * u + np.sin(roll) * v
        R = np.column_stack([x, np.cross(a, x), a])
        q = S._quat(a, roll)
        assert q[0] >= 0 and np.allclose(q, mat_to_quat(R), atol=1e-12)


def test_same_seed_same_grasps(hand, graspers):
    obj, ag = graspers("cd_case")
    a = sample_grasps(obj, hand, 8, seed=11, grasper=ag)
    b = sample_grasps(obj, hand, 8, seed=11)
    c = sample_grasps(obj, hand, 8, seed=12, grasper=ag)
    assert all(np.array_equal(x.position, y.position) and np.array_equal(x.quaternion, y.quaternion)
               and x.spread == y.spread and x.preshape == y.preshape for x, y in zip(a, b))
    assert not all(np.array_equal(x.position, y.position) for x, y in zip(a, c))


def test_level_line_spans_the_narrowest_side_of_a_turned_box():
    """The levelled approach points straight down, through the middle of the footprint's
    narrowest width, with the hand's y axis across it: a 90 x 40 mm box turned 37 deg about the
    vertical (off any grid of rolls) and shifted, its centre of mass off the footprint's middle."""
    box = trimesh.creation.box([0.09, 0.04, 0.01])
    turn = trimesh.transformations.rotation_matrix(np.radians(37.0), [0, 0, 1])
    box.apply_transform(turn)
    box.apply_translation([0.02, -0.01, 0.005])
    across = turn[:3, :3] @ np.array([0.0, 1.0, 0.0])
    obj = type("Flat", (), {"vertices": box.vertices, "com": np.array([0.03, -0.01, 0.005]),
                            "principal_axes": np.eye(3), "extents": box.extents})()
    lines = S._Lines(obj, box, np.array([0.0, 0.0, 1.0]))
    aim, a, roll = lines.level_line()
    assert np.allclose(a, [0.0, 0.0, -1.0])
    R = np.array([quat_rotate(S._quat(a, roll), e) for e in np.eye(3)]).T
    assert abs(R[:, 1] @ across) == pytest.approx(1.0, abs=1e-12)  # hand y across the 40 mm side
    assert (aim - [0.02, -0.01, 0.005]) @ across == pytest.approx(0.0, abs=1e-12)  # its middle
    assert aim[2] == pytest.approx(0.005)


def test_the_cd_case_gets_level_centred_pinches_and_every_grasp_stays_clear(hand, graspers):
    """The CD case's set in ``reproduce goins --quick`` (seed 8000): the table stops every
    precision and pinch candidate (docs/objects.md, "Flat objects"); levelled, its pinches come
    straight down with F1 and F2 across the 125 mm side through the middle, both fingertips at
    table height, and every grasp of the set is clear of the case and the table."""
    obj, ag = graspers("cd_case")
    grasps, modes = S.sample_grasps_by_mode(obj, hand, 22, seed=8000, grasper=ag)
    pinches = [g for g, m in zip(grasps, modes) if m == "pinch"]
    assert len(pinches) >= 3
    tip_r = float(hand.kinematics().model.geom("f1_distal").size[0])
    for g in pinches:
        z = quat_rotate(g.quaternion, np.array([0.0, 0.0, 1.0]))
        x = quat_rotate(g.quaternion, np.array([1.0, 0.0, 0.0]))
        assert z == pytest.approx([0.0, 0.0, -1.0], abs=1e-9)  # straight down
        assert abs(x[1]) == pytest.approx(1.0, abs=1e-9)  # F1-F2 along the case's 125 mm side
        assert np.allclose(g.position[:2], 0.0, atol=1e-9)  # through the middle
        tips = ag.line_probe(g.position, g.quaternion, g.spread, g.preshape, z).fingertips(0.0)
        assert np.all(np.abs(tips[:2, 2] - tip_r) < 1.5e-3), tips  # F1 and F2 at table height
    for g in grasps:
        assert _place(ag, (g.position, g.quaternion, g.spread, g.preshape)) >= MIN, g.id
        o, t, _ = _pair_distances(ag)
        assert min(o, t) >= MIN, (g.id, o, t)
        assert _table_gap_by_geometry(ag) >= MIN - 1e-9, g.id


def _open_box(inner: float = 0.08, wall: float = 0.01) -> trimesh.Trimesh:
    """A cup: a floor and four walls, each a closed box, the top open (a hollow shell)."""
    h, w = inner + wall, inner + 2 * wall
    slabs = [trimesh.creation.box((w, w, wall), trimesh.transformations.translation_matrix((0, 0, wall / 2)))]
    for x, y, ex, ey in ((1, 0, wall, w), (-1, 0, wall, w), (0, 1, w, wall), (0, -1, w, wall)):
        c = (x * (inner + wall) / 2, y * (inner + wall) / 2, wall + inner / 2)
        slabs.append(trimesh.creation.box((ex, ey, inner), trimesh.transformations.translation_matrix(c)))
    return trimesh.util.concatenate(slabs)


def test_ray_hits_is_the_closed_form_on_a_box():
    box = trimesh.creation.box((0.1, 0.1, 0.1))
    obj = dataclasses.replace(builtin_object("cracker_box"), vertices=box.vertices, faces=box.faces)
    lines = S._Lines(obj, box, np.array([0.0, 0.0, 1.0]))
    assert lines._ray_hits(np.zeros(3), np.array([0.0, 0.0, 1.0]))  # from inside: the top face
    assert lines._ray_hits(np.array([0.0, 0.0, -0.2]), np.array([0.0, 0.0, 1.0]))  # through it from below
    assert not lines._ray_hits(np.array([0.0, 0.0, 0.2]), np.array([0.0, 0.0, 1.0]))  # away from it
    assert not lines._ray_hits(np.array([0.0, 0.06, -0.2]), np.array([0.0, 0.0, 1.0]))  # past its side


def test_surface_aims_avoid_the_inside_of_a_hollow_shell():
    """Most of a cup's inner wall area faces another wall; the sampler's surface aims are drawn again while their
    outward normal meets the object, so nearly none is on an inside face."""
    cup = _open_box()
    obj = dataclasses.replace(builtin_object("cracker_box"), vertices=cup.vertices, faces=cup.faces)
    lines = S._Lines(obj, cup, np.array([0.0, 0.0, 1.0]))
    normals = lines.normals
    hidden = lambda pt, face: lines.hidden(pt, normals[face])  # noqa: E731
    raw = np.mean([hidden(*lines.surface_point(s)) for s in range(300)])
    assert raw > 0.3
    rng, aims = np.random.default_rng(0), []
    while len(aims) < 300:
        pt, a, kind = lines.draw(rng)
        if kind == "surface":
            aims.append((pt, a))
    x, y, z = np.abs(np.array([p for p, _ in aims])).T
    on_wall = lambda u, v: np.isclose(u, 0.04, atol=1e-9) & (v <= 0.04 + 1e-9)  # noqa: E731
    inner_wall = (on_wall(x, y) | on_wall(y, x)) & (z > 0.01)
    assert inner_wall.mean() < 0.02, inner_wall.mean()


def test_the_hull_shortcut_agrees_with_the_ray_cast():
    obj = builtin_object("pitcher")
    lines = S._Lines(obj, obj.mesh, np.array([0.0, 0.0, 1.0]))
    for seed in range(200):
        pt, face = lines.surface_point(seed)
        n = lines.normals[face]
        assert lines.hidden(pt, n) == lines._ray_hits(pt + 1e-4 * n, n), seed
