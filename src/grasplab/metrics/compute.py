"""All twelve Table 1 metrics of many grasps at once, and of one: ``compute_metrics_batch`` and
``compute_metrics``.

The twelve metrics are computed in one way only, for a chunk of grasps at once by array
operations (the ``*_many`` functions of :mod:`~grasplab.metrics.fingers`,
:mod:`~grasplab.metrics.polygon`, :mod:`~grasplab.metrics.symmetry` and
:mod:`~grasplab.metrics.energy`, and :func:`~grasplab.metrics.wrench.wrench_space_batch`);
:func:`compute_metrics` is :func:`compute_metrics_batch` of one grasp. A grasp's row never
depends on the other grasps of its call, so the chunk size and the number of workers or threads
do not change a bit of the table. A grasp without contacts gets NaN everywhere with a reason,
never zeros, and one bad grasp never stops the rest: invalid input becomes a NaN row with the
error message as its reason.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial

import numpy as np

from grasplab.errors import MetricsError
from grasplab.metrics.energy import grasp_energy_many
from grasplab.metrics.fingers import (
    finger_extension_many,
    finger_flexion,
    finger_limit_many,
    finger_spread_many,
    spread_arrays,
)
from grasplab.metrics.inputs import EnergySamples, GraspContacts, ObjectGeometry
from grasplab.metrics.names import METRIC_NAMES
from grasplab.metrics.polygon import equilateralness_many, grasp_volume_many, volume_enclosed_many
from grasplab.metrics.records import NAN, GraspMetrics, MetricsConfig, MetricsTable
from grasplab.metrics.symmetry import parallel_symmetry_many, perpendicular_symmetry_many, skewness_many
from grasplab.metrics.wrench import wrench_space_batch
from grasplab.util import check_count, frozen, ordered_map, thread_map

__all__ = ["compute_metrics", "compute_metrics_batch"]

# The reasons of a partly defined row.
_NO_JOINTS = "finger_extension, finger_limit: no finger joints given"
_NO_SPREAD = "finger_spread: the hand has no spread joint"
_NO_INTERIOR = "volume_enclosed: the object has no volume to sample"
_NO_ENERGY = "grasp_energy: no hand sample points given"

# Errors a grasp's input may cause; the batch turns them into that grasp's NaN row.
_GRASP_ERRORS = (MetricsError, ValueError, FloatingPointError, np.linalg.LinAlgError)

#: A chunk's rows: values (b, 12), reasons, force closure (b,).
_Rows = tuple[np.ndarray, list[str], np.ndarray]


def _padded(arrays: list[np.ndarray], counts: np.ndarray, fill: float) -> np.ndarray:
    """(b, max count, ...) array of b arrays (count_i, ...), padding rows set to ``fill``."""
    out = np.full((len(arrays), int(counts.max())) + arrays[0].shape[1:], fill, dtype=arrays[0].dtype)
    out[np.arange(out.shape[1]) < counts[:, None]] = np.concatenate(arrays)
    return out


def _energy_many(es: list[EnergySamples | None], config: MetricsConfig) -> np.ndarray:
    """(b,) grasp energies, NaN where there are no samples.

    Grasps are grouped by sample count (and whether object normals are given), so that each
    group is a dense array (a row's mean adds as that grasp's own samples alone would).
    """
    out = np.full(len(es), NAN)
    groups: dict[tuple[int, bool], list[int]] = {}
    for i, e in enumerate(es):
        if e is not None:
            groups.setdefault((e.points.shape[0], e.object_normals is None), []).append(i)
    for (_, no_normals), rows in groups.items():
        sel = [es[i] for i in rows]
        out[rows] = grasp_energy_many(
            np.stack([e.points for e in sel]),
            np.stack([e.normals for e in sel]),
            np.stack([e.closest for e in sel]),
            None if no_normals else np.stack([e.object_normals for e in sel]),
            config.energy_length_unit,
            config.energy_alignment_weight,
        )
    return out


def _metrics_many(
    cs: list[GraspContacts], es: list[EnergySamples | None], obj: ObjectGeometry, config: MetricsConfig
) -> _Rows:
    """The rows of b grasps of one hand (same finger count, each with contacts): the twelve
    metrics as array operations over the grasps, a grasp's row independent of the others. Python
    loops over the grasps only gather their arrays and join their reasons.
    """
    b, f = len(cs), cs[0].n_fingers
    n = np.array([c.n_contacts for c in cs])
    pts = _padded([c.points for c in cs], n, 0.0)
    nrm = _padded([c.normals for c in cs], n, 0.0)
    finger = _padded([c.finger for c in cs], n, -2)  # -2: padding, no finger and not the palm
    mask = np.arange(pts.shape[1]) < n[:, None]
    tips = np.stack([c.fingertips for c in cs])
    palm = np.stack([c.palm_position for c in cs])
    frames = np.stack([c.palm_frame for c in cs])
    approach = frames[:, :, 2]
    com, axis = obj.center_of_mass, obj.principal_axes[:, 0]

    # every grasp's joints in one flexion call: finger i of grasp g is slot g * f + i
    joints = np.array([c.joint_values.shape[0] for c in cs])
    slot = np.repeat(np.arange(b) * f, joints) + np.concatenate([c.joint_finger for c in cs])
    flex = finger_flexion(
        np.concatenate([c.joint_values for c in cs]), np.concatenate([c.joint_limits for c in cs]), slot, b * f
    ).reshape(b, f)
    ext = finger_extension_many(flex)
    spread = finger_spread_many(*spread_arrays([c.spread for c in cs], [c.spread_limits for c in cs]))
    volume = grasp_volume_many(tips, palm, approach)
    no_interior = obj.interior_points.shape[0] == 0
    if no_interior:
        enclosed = np.full(b, NAN)
    else:
        enclosed = volume_enclosed_many(obj.interior_points, tips, pts, mask, palm, approach)
    scale = config.torque_scale if config.torque_scale is not None else obj.max_radius
    ws = wrench_space_batch(pts, nrm, config.friction, config.edges, scale, center=com, counts=n)
    energy = _energy_many(es, config)

    values = np.column_stack([
        equilateralness_many(pts, finger, tips),
        volume,
        ext,
        spread,
        finger_limit_many(flex, config.eta, config.lam),
        parallel_symmetry_many(pts, mask, com, axis, obj.hull_vertices),
        perpendicular_symmetry_many(pts, mask, com, axis, obj.hull_vertices),
        enclosed,
        skewness_many(frames[:, :, config.hand_axis], axis),
        ws.epsilon,
        ws.volume,
        energy,
    ])
    reasons = []
    for i in range(b):
        why = [_NO_JOINTS] if np.isnan(ext[i]) else []
        why += [_NO_SPREAD] if np.isnan(spread[i]) else []
        why += [_NO_INTERIOR] if no_interior else []
        why += [_NO_ENERGY] if es[i] is None else []
        reasons.append("; ".join(why))
    return values, reasons, np.asarray(ws.force_closure, dtype=bool)


def _checked_row(values: np.ndarray, reason: str, obj: ObjectGeometry) -> tuple[np.ndarray, str, bool]:
    """A computed row as GraspMetrics accepts it, or the NaN row that says why it does not (an
    infinite value, a NaN without a reason)."""
    try:
        m = GraspMetrics.from_values(values, reason, obj.volume_fallback)
    except MetricsError as exc:
        m = GraspMetrics.nan(f"invalid input: {exc}", obj.volume_fallback)
    return m.values, m.reason, m.force_closure


def _entry_row(
    c: GraspContacts | Exception | None, e: EnergySamples | None, obj: ObjectGeometry, config: MetricsConfig
) -> tuple[np.ndarray, str, bool]:
    """The row of one batch entry on its own, under the caller's floating-point error state:
    what _metrics_many gives it, or the NaN row that says what is wrong with it."""
    if c is None:
        m = GraspMetrics.nan("no contacts", obj.volume_fallback)
    elif isinstance(c, Exception):
        m = GraspMetrics.nan(f"invalid input: {c}", obj.volume_fallback)
    elif c.n_contacts == 0:
        m = GraspMetrics.nan("no contacts", obj.volume_fallback)
    else:
        try:
            v, r, _ = _metrics_many([c], [e], obj, config)
        except _GRASP_ERRORS as exc:
            m = GraspMetrics.nan(f"invalid input: {exc}", obj.volume_fallback)
        else:
            return _checked_row(v[0], r[0], obj)
    return m.values, m.reason, m.force_closure


def _chunk_metrics(
    chunk: list[tuple[GraspContacts | Exception | None, EnergySamples | None]],
    obj: ObjectGeometry,
    config: MetricsConfig,
) -> _Rows:
    """The rows of a chunk of batch entries.

    Grasps with contacts (and energy samples or None) go through _metrics_many together, one
    group per finger count. The rest take _entry_row one by one: entries without contacts or
    not a grasp, and the grasps of a group that raised (so that the error is the bad grasp's
    alone). Under np.seterr(...="raise") every entry takes _entry_row, so that a grasp whose
    computation meets a floating-point error gets that error as its reason.
    """
    b = len(chunk)
    values = np.full((b, len(METRIC_NAMES)), NAN)
    reasons = [""] * b
    closure = np.zeros(b, dtype=bool)
    groups: dict[int, list[int]] = {}
    raising = "raise" in np.geterr().values()
    for i, (c, e) in enumerate(chunk):
        usable = isinstance(c, GraspContacts) and c.n_contacts and (e is None or isinstance(e, EnergySamples))
        if usable and not raising:
            groups.setdefault(c.n_fingers, []).append(i)  # type: ignore[union-attr]
    done = np.zeros(b, dtype=bool)
    for rows in groups.values():
        try:
            with np.errstate(all="ignore"):
                cs, es = [chunk[i][0] for i in rows], [chunk[i][1] for i in rows]
                v, r, fc = _metrics_many(cs, es, obj, config)  # type: ignore[arg-type]
        except _GRASP_ERRORS:
            continue  # _entry_row says which grasp
        values[rows], closure[rows], done[rows] = v, fc, True
        for k, i in enumerate(rows):
            reasons[i] = r[k]
        for k in np.flatnonzero(~np.isfinite(v).all(axis=1)):  # NaN only with a reason, never inf
            values[rows[k]], reasons[rows[k]], closure[rows[k]] = _checked_row(v[k], r[k], obj)
    for i in np.flatnonzero(~done):
        values[i], reasons[i], closure[i] = _entry_row(chunk[i][0], chunk[i][1], obj, config)  # type: ignore[arg-type]
    return values, reasons, closure


def compute_metrics_batch(
    contacts: Sequence[GraspContacts | Exception | None],
    obj: ObjectGeometry,
    energy: Sequence[EnergySamples | None] | None = None,
    config: MetricsConfig = MetricsConfig(),
    workers: int = 1,
    chunk_size: int = 64,
    threads: int = 1,
) -> MetricsTable:
    """The twelve metrics of many grasps of one object; one bad grasp never stops the rest.

    Args:
        contacts: g grasps; an entry may also be None (no closing result: "no contacts") or an
            exception the caller caught while building it (its message becomes the reason), so a
            loader can pass on what failed without a crash.
        obj: the object all grasps hold.
        energy: g energy inputs (entries may be None), or None for none at all.
        config: metric parameters.
        workers: processes to spread the grasps over (1 = this process): joblib's loky
            workers (:func:`grasplab.util.ordered_map`), started by the first call in a process
            (about a second) and reused by later calls.
        chunk_size: grasps computed together by array operations (and per task sent to a
            worker); the values do not depend on it.
        threads: threads in this process when ``workers`` is 1, one chunk each: scipy's qhull
            releases the GIL, and the hulls are most of the time (no start-up cost).

    Returns:
        A :class:`MetricsTable` with one row per grasp, in input order; the same values whatever
        ``workers``, ``threads`` and ``chunk_size`` are.
    """
    g = len(contacts)
    if energy is not None and len(energy) != g:
        raise MetricsError(f"energy: expected {g} entries (one per grasp), got {len(energy)}")
    workers = check_count(workers, "workers", 1, error=MetricsError)
    chunk_size = check_count(chunk_size, "chunk_size", 1, error=MetricsError)
    threads = check_count(threads, "threads", 1, error=MetricsError)
    pairs = [(c, None if energy is None else energy[i]) for i, c in enumerate(contacts)]
    order = np.arange(g)
    if max(workers, threads) > 1:
        # Chunks that cost alike, so that the workers finish together: a grasp's hull grows
        # steeply with its contacts, so the grasps are dealt out by contact count, and every
        # worker gets several chunks.
        chunk_size = min(chunk_size, max(8, -(-g // (4 * max(workers, threads)))))
        n_chunks = -(-g // chunk_size)
        cost = np.array([c.n_contacts if isinstance(c, GraspContacts) else 0 for c in contacts])
        order = np.concatenate([np.argsort(-cost, kind="stable")[k::n_chunks] for k in range(n_chunks)])
    chunks = [[pairs[i] for i in order[k : k + chunk_size]] for k in range(0, g, chunk_size)]
    if workers > 1:
        # loky processes are started once per process and reused by later calls (a pool per
        # call would cost more than a call's work on a table of a few hundred grasps)
        parts = ordered_map(_chunk_metrics, [(chunk, obj, config) for chunk in chunks], workers)
    else:
        parts = thread_map(partial(_chunk_metrics, obj=obj, config=config), chunks, threads)
    values = np.full((g, len(METRIC_NAMES)), NAN)
    closure = np.zeros(g, dtype=bool)
    reasons = [""] * g
    if parts:  # back into input order
        values[order] = np.concatenate([p[0] for p in parts])
        closure[order] = np.concatenate([p[2] for p in parts])
        for i, r in zip(order, (r for p in parts for r in p[1])):
            reasons[i] = r
    failed = int(np.isnan(values).all(axis=1).sum())
    fallback = np.full(g, obj.volume_fallback)  # every row, NaN rows included
    return MetricsTable(frozen(values), tuple(reasons), frozen(fallback), frozen(closure), failed)


def compute_metrics(
    contacts: GraspContacts,
    obj: ObjectGeometry,
    energy: EnergySamples | None = None,
    config: MetricsConfig = MetricsConfig(),
) -> GraspMetrics:
    """The twelve metrics of one closed grasp: :func:`compute_metrics_batch` of that grasp alone.

    Args:
        contacts: the closed grasp (object frame).
        obj: the grasped object (same frame).
        energy: hand surface samples for the contact energy, or None (energy is then NaN).
        config: metric parameters.

    Returns:
        A :class:`GraspMetrics`; all NaN with reason "no contacts" when the grasp touches
        nothing, or with reason "invalid input: ..." when it cannot be computed.
    """
    return compute_metrics_batch([contacts], obj, [energy], config).row(0)
