"""All twelve Table 1 metrics of a grasp at once: ``compute_metrics`` and its batch form.

The result is a frozen :class:`GraspMetrics` with one field per column of ``METRIC_NAMES`` (in
that order), a reason for every NaN, and the volume-fallback flag. A grasp without contacts gets
NaN everywhere with a reason, never zeros. :func:`compute_metrics_batch` never stops over one bad
grasp: invalid input becomes a NaN row with the error message as its reason. It computes a chunk
of grasps at once with array operations (the ``*_many`` functions), the same values as
:func:`compute_metrics` per grasp to rounding, which stays the reference definition.
"""

from __future__ import annotations

from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, fields

import numpy as np

from grasplab.errors import MetricsError
from grasplab.metrics import kinematic as K
from grasplab.metrics._validate import finite_scalar, frozen
from grasplab.metrics.energy import GRASPIT_ALIGNMENT_WEIGHT, GRASPIT_LENGTH_UNIT, grasp_energy, grasp_energy_many
from grasplab.metrics.inputs import EnergySamples, GraspContacts, ObjectGeometry
from grasplab.metrics.names import METRIC_NAMES
from grasplab.metrics.wrench import wrench_space_batch, wrench_space_checked

__all__ = ["MetricsConfig", "GraspMetrics", "MetricsTable", "compute_metrics", "compute_metrics_batch"]

NAN = float("nan")

# The reasons of a partly defined row, shared by compute_metrics and the batch path so that
# both say exactly the same.
_NO_JOINTS = "finger_extension, finger_limit: no finger joints given"
_NO_SPREAD = "finger_spread: the hand has no spread joint"
_NO_INTERIOR = "volume_enclosed: the object has no volume to sample"
_NO_ENERGY = "grasp_energy: no hand sample points given"


@dataclass(frozen=True)
class MetricsConfig:
    """Parameters of the metrics (defaults are grasplab's documented choices).

    Attributes:
        friction: Coulomb friction coefficient of the contacts, >= 0 (default 0.5, Dex-Net's).
        edges: friction-cone edges (default 8).
        torque_scale: metres, > 0, or None for the object's ``max_radius`` (GraspIt!).
        hand_axis: which palm-frame column is the hand's principal axis for skewness (default 1,
            the thumb-finger opposition axis y of grasplab's hand frame).
        eta: finger-limit flexion threshold in [0, 1) (default 0.5).
        lam: finger-limit ramp width > 0 (default 0.5).
        energy_length_unit: metres per energy distance unit (default 1e-3, GraspIt!'s mm).
        energy_alignment_weight: weight of the energy's misalignment term (default 50).
    """

    friction: float = 0.5
    edges: int = 8
    torque_scale: float | None = None
    hand_axis: int = 1
    eta: float = 0.5
    lam: float = 0.5
    energy_length_unit: float = GRASPIT_LENGTH_UNIT
    energy_alignment_weight: float = GRASPIT_ALIGNMENT_WEIGHT

    def __post_init__(self) -> None:
        finite_scalar("MetricsConfig.friction", self.friction, 0.0)
        if isinstance(self.edges, bool) or not isinstance(self.edges, (int, np.integer)) or self.edges < 3:
            raise MetricsError(f"MetricsConfig.edges: expected an integer >= 3, got {self.edges!r}")
        if self.torque_scale is not None:
            finite_scalar("MetricsConfig.torque_scale", self.torque_scale, 0.0, low_open=True)
        if self.hand_axis not in (0, 1, 2) or isinstance(self.hand_axis, bool):
            raise MetricsError(f"MetricsConfig.hand_axis: expected 0, 1 or 2 (a palm-frame column), got {self.hand_axis!r}")
        eta = finite_scalar("MetricsConfig.eta", self.eta, 0.0)
        if eta >= 1.0:
            raise MetricsError(f"MetricsConfig.eta: expected a value in [0, 1), got {eta}")
        finite_scalar("MetricsConfig.lam", self.lam, 0.0, low_open=True)
        finite_scalar("MetricsConfig.energy_length_unit", self.energy_length_unit, 0.0, low_open=True)
        finite_scalar("MetricsConfig.energy_alignment_weight", self.energy_alignment_weight, 0.0)


@dataclass(frozen=True)
class GraspMetrics:
    """The twelve Table 1 metrics of one grasp (units and ranges in docs/metrics.md).

    Fields follow ``METRIC_NAMES`` in order; NaN means "not computable for this grasp" and is
    explained in ``reason``.

    Attributes:
        equilateralness: [0, 1].
        grasp_volume: cm^3, [0, 669] for the BarrettHand.
        finger_extension: [0, 1].
        finger_spread: [0, 1].
        finger_limit: [0, 1].
        parallel_symmetry: [0, 0.5].
        perpendicular_symmetry: [0.5, 1].
        volume_enclosed: [0, 1].
        skewness: degrees, [0, 180].
        epsilon: >= 0 (wrench units).
        wrench_volume: >= 0 (wrench units^6).
        grasp_energy: >= 0.
        reason: "" when every value is defined, else "; "-joined "metric: why" items (or one
            grasp-level reason such as "no contacts").
        volume_fallback: True when the volume-based metrics used the object's convex hull.
        force_closure: whether the wrench space contains the origin strictly (epsilon > 0).
    """

    equilateralness: float
    grasp_volume: float
    finger_extension: float
    finger_spread: float
    finger_limit: float
    parallel_symmetry: float
    perpendicular_symmetry: float
    volume_enclosed: float
    skewness: float
    epsilon: float
    wrench_volume: float
    grasp_energy: float
    reason: str = ""
    volume_fallback: bool = False
    force_closure: bool = False

    def __post_init__(self) -> None:
        for name in METRIC_NAMES:
            v = getattr(self, name)
            if not isinstance(v, float):
                object.__setattr__(self, name, float(v))
        vals = self.values
        if np.isinf(vals).any():
            raise MetricsError(f"GraspMetrics: infinite value in {METRIC_NAMES[int(np.argmax(np.isinf(vals)))]}")
        if np.isnan(vals).any() and not self.reason:
            raise MetricsError("GraspMetrics: a NaN metric needs a reason")

    @property
    def values(self) -> np.ndarray:
        """(12,) float array aligned with ``METRIC_NAMES``."""
        return np.array([getattr(self, n) for n in METRIC_NAMES], dtype=np.float64)

    @classmethod
    def nan(cls, reason: str, volume_fallback: bool = False) -> "GraspMetrics":
        """All twelve metrics NaN, e.g. for a grasp without contacts or an infeasible pose.

        Args:
            reason: why (non-empty), e.g. "no contacts" or "infeasible: palm inside the object".
        """
        if not reason:
            raise MetricsError("GraspMetrics.nan: reason must not be empty")
        return cls(*([NAN] * len(METRIC_NAMES)), reason=reason, volume_fallback=volume_fallback)

    @classmethod
    def from_values(cls, values: np.ndarray, reason: str = "", volume_fallback: bool = False) -> "GraspMetrics":
        """Build from a (12,) array aligned with ``METRIC_NAMES``."""
        v = np.asarray(values, dtype=np.float64)
        if v.shape != (len(METRIC_NAMES),):
            raise MetricsError(f"GraspMetrics.from_values: expected shape ({len(METRIC_NAMES)},), got {v.shape}")
        return cls(*[float(x) for x in v], reason=reason, volume_fallback=volume_fallback, force_closure=bool(v[9] > 0))


# The dataclass fields must mirror METRIC_NAMES: a renamed column fails at import, not in a table.
if tuple(f.name for f in fields(GraspMetrics))[: len(METRIC_NAMES)] != METRIC_NAMES:  # pragma: no cover
    raise ImportError("GraspMetrics fields no longer match METRIC_NAMES; update both together")


def compute_metrics(
    contacts: GraspContacts,
    obj: ObjectGeometry,
    energy: EnergySamples | None = None,
    config: MetricsConfig = MetricsConfig(),
) -> GraspMetrics:
    """The twelve metrics of one closed grasp.

    Args:
        contacts: the closed grasp (object frame).
        obj: the grasped object (same frame).
        energy: hand surface samples for the contact energy, or None (energy is then NaN).
        config: metric parameters.

    Returns:
        A :class:`GraspMetrics`; all NaN with reason "no contacts" when the grasp touches nothing.
    """
    if contacts.n_contacts == 0:
        return GraspMetrics.nan("no contacts", obj.volume_fallback)
    reasons: list[str] = []
    pts = contacts.points
    approach = contacts.palm_frame[:, 2]
    axis = obj.principal_axes[:, 0]

    flex = K.finger_flexion(contacts.joint_values, contacts.joint_limits, contacts.joint_finger, contacts.n_fingers)
    ext = K.finger_extension(flex)
    lim = K.finger_limit(flex, config.eta, config.lam)
    if np.isnan(ext):
        reasons.append(_NO_JOINTS)
    spread = K.finger_spread(contacts.spread, contacts.spread_limits)
    if np.isnan(spread):
        reasons.append(_NO_SPREAD)

    region = K.grasp_region_points(contacts.fingertips, pts, contacts.palm_position, approach)
    enclosed = K.volume_enclosed(obj.interior_points, region, x_sorted=True)
    if obj.interior_points.shape[0] == 0:
        enclosed = NAN
        reasons.append(_NO_INTERIOR)

    scale = config.torque_scale if config.torque_scale is not None else obj.max_radius
    ws = wrench_space_checked(pts, contacts.normals, config.friction, config.edges, scale, obj.center_of_mass)

    if energy is None:
        e = NAN
        reasons.append(_NO_ENERGY)
    else:
        e = grasp_energy(
            energy.points,
            energy.normals,
            energy.closest,
            energy.object_normals,
            config.energy_length_unit,
            config.energy_alignment_weight,
        )

    return GraspMetrics(
        equilateralness=K.equilateralness(pts, contacts.finger, contacts.fingertips),
        grasp_volume=K.grasp_volume(contacts.fingertips, contacts.palm_position, approach),
        finger_extension=ext,
        finger_spread=spread,
        finger_limit=lim,
        parallel_symmetry=K.parallel_symmetry(pts, obj.center_of_mass, axis, obj.hull_vertices),
        perpendicular_symmetry=K.perpendicular_symmetry(pts, obj.center_of_mass, axis, obj.hull_vertices),
        volume_enclosed=enclosed,
        skewness=K.skewness(contacts.palm_frame[:, config.hand_axis], axis),
        epsilon=ws.epsilon,
        wrench_volume=ws.volume,
        grasp_energy=e,
        reason="; ".join(reasons),
        volume_fallback=obj.volume_fallback,
        force_closure=ws.force_closure,
    )


@dataclass(frozen=True)
class MetricsTable:
    """The metrics of g grasps, row-aligned with the input sequence.

    Attributes:
        values: (g, 12) float, columns ``METRIC_NAMES``; NaN where not computable.
        reason: g strings, "" for a fully defined row.
        volume_fallback: (g,) bool.
        force_closure: (g,) bool.
        n_failed: rows that are all NaN (no contacts, invalid input, infeasible).
    """

    values: np.ndarray
    reason: tuple[str, ...]
    volume_fallback: np.ndarray
    force_closure: np.ndarray
    n_failed: int

    def __post_init__(self) -> None:
        g = self.values.shape[0]
        if self.values.shape != (g, len(METRIC_NAMES)) or len(self.reason) != g:
            raise MetricsError(f"MetricsTable: values must be (g, {len(METRIC_NAMES)}) with g reasons")
        if self.volume_fallback.shape != (g,) or self.force_closure.shape != (g,):
            raise MetricsError("MetricsTable: volume_fallback and force_closure must have shape (g,)")

    def __len__(self) -> int:
        return int(self.values.shape[0])

    def column(self, name: str) -> np.ndarray:
        """(g,) values of one metric column.

        Raises:
            KeyError: naming the valid metric names.
        """
        if name not in METRIC_NAMES:
            raise KeyError(f"unknown metric {name!r}; valid: {', '.join(METRIC_NAMES)}")
        return self.values[:, METRIC_NAMES.index(name)]


# Errors a grasp's input may cause; the batch turns them into that grasp's NaN row.
_GRASP_ERRORS = (MetricsError, ValueError, FloatingPointError, np.linalg.LinAlgError)


def _safe_metrics(
    c: GraspContacts | Exception | None, obj: ObjectGeometry, e: EnergySamples | None, config: MetricsConfig
) -> GraspMetrics:
    """compute_metrics for one batch entry, turning what is wrong with it into a NaN row."""
    if c is None:
        return GraspMetrics.nan("no contacts", obj.volume_fallback)
    if isinstance(c, Exception):
        return GraspMetrics.nan(f"invalid input: {c}", obj.volume_fallback)
    try:
        return compute_metrics(c, obj, e, config)
    except _GRASP_ERRORS as exc:
        return GraspMetrics.nan(f"invalid input: {exc}", obj.volume_fallback)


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
    group is a dense array whose row means add exactly as grasp_energy's do.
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
    """compute_metrics of b grasps of one hand (same finger count, each with contacts) at once.

    The same definitions as compute_metrics, as array operations over the grasps
    (kinematic.*_many, energy.grasp_energy_many, wrench_space_batch), equal to its values to
    rounding; Python loops over the grasps only gather their arrays and join their reasons.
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
    flex = K.finger_flexion(
        np.concatenate([c.joint_values for c in cs]), np.concatenate([c.joint_limits for c in cs]), slot, b * f
    ).reshape(b, f)
    ext = K.finger_extension_many(flex)
    spread = K.finger_spread_many(
        np.array([NAN if c.spread is None else c.spread for c in cs]),
        np.array([(NAN, NAN) if c.spread_limits is None else c.spread_limits for c in cs]),
    )
    if f == 3:
        volume = K.grasp_volume_many(tips, palm, approach)
    else:  # f < 3 is 0 and f > 3 a hull: per grasp
        volume = np.array([K.grasp_volume(c.fingertips, c.palm_position, c.palm_frame[:, 2]) for c in cs])
    no_interior = obj.interior_points.shape[0] == 0
    if no_interior:
        enclosed = np.full(b, NAN)
    else:
        enclosed = K.volume_enclosed_many(obj.interior_points, tips, pts, mask, palm, approach)
    scale = config.torque_scale if config.torque_scale is not None else obj.max_radius
    ws = wrench_space_batch(pts, nrm, config.friction, config.edges, scale, center=com, counts=n)
    energy = _energy_many(es, config)

    values = np.column_stack([
        K.equilateralness_many(pts, finger, tips),
        volume,
        ext,
        spread,
        K.finger_limit_many(flex, config.eta, config.lam),
        K.parallel_symmetry_many(pts, mask, com, axis, obj.hull_vertices),
        K.perpendicular_symmetry_many(pts, mask, com, axis, obj.hull_vertices),
        enclosed,
        K.skewness_many(frames[:, :, config.hand_axis], axis),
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


def _chunk_metrics(
    chunk: list[tuple[GraspContacts | Exception | None, EnergySamples | None]],
    obj: ObjectGeometry,
    config: MetricsConfig,
) -> _Rows:
    """The rows of a chunk of batch entries, equal to _safe_metrics of each entry.

    Grasps with contacts (and energy samples or None) go through _metrics_many, one group per
    finger count. _safe_metrics does the rest: entries without contacts or not a grasp, a group
    that raised, and rows GraspMetrics would reject (an infinite value, a NaN without reason),
    so that what is wrong is said exactly as compute_metrics says it. Under np.seterr(...="raise")
    every entry takes _safe_metrics, the one path that raises FloatingPointError exactly where
    compute_metrics does.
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
            continue  # _safe_metrics says which grasp
        values[rows], closure[rows], done[rows] = v, fc, True
        for i, why in zip(rows, r):
            reasons[i] = why
    said = np.array([bool(r) for r in reasons])
    unexplained = np.isinf(values).any(axis=1) | (np.isnan(values).any(axis=1) & ~said)
    for i in np.flatnonzero(~done | unexplained):
        m = _safe_metrics(chunk[i][0], obj, chunk[i][1], config)  # type: ignore[arg-type]
        values[i], reasons[i], closure[i] = m.values, m.reason, m.force_closure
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
    """:func:`compute_metrics` over many grasps of one object; one bad grasp never stops the rest.

    Args:
        contacts: g grasps; an entry may also be None (no closing result: "no contacts") or an
            exception the caller caught while building it (its message becomes the reason), so a
            loader can pass on what failed without a crash.
        obj: the object all grasps hold.
        energy: g energy inputs (entries may be None), or None for none at all.
        config: metric parameters.
        workers: processes to spread the grasps over (1 = this process): joblib's loky
            workers, started by the first call of a session (about a second) and reused by
            later calls.
        chunk_size: grasps computed together by array operations (and per task sent to a
            worker); the values do not depend on it.
        threads: threads in this process when ``workers`` is 1, one chunk each: scipy's qhull
            releases the GIL, and the hulls are most of the time (no start-up cost).

    Returns:
        A :class:`MetricsTable` with one row per grasp, in input order; the same values whatever
        ``workers`` is.
    """
    g = len(contacts)
    if energy is not None and len(energy) != g:
        raise MetricsError(f"energy: expected {g} entries (one per grasp), got {len(energy)}")
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise MetricsError(f"workers: expected an integer >= 1, got {workers!r}")
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)) or chunk_size < 1:
        raise MetricsError(f"chunk_size: expected an integer >= 1, got {chunk_size!r}")
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
        raise MetricsError(f"threads: expected an integer >= 1, got {threads!r}")
    pairs = [(c, None if energy is None else energy[i]) for i, c in enumerate(contacts)]
    order = np.arange(g)
    if max(int(workers), int(threads)) > 1:
        # Chunks that cost alike, so that the workers finish together: a grasp's hull grows
        # steeply with its contacts, so the grasps are dealt out by contact count, and every
        # worker gets several chunks.
        chunk_size = min(int(chunk_size), max(8, -(-g // (4 * max(int(workers), int(threads))))))
        n_chunks = -(-g // chunk_size)
        cost = np.array([c.n_contacts if isinstance(c, GraspContacts) else 0 for c in contacts])
        order = np.concatenate([np.argsort(-cost, kind="stable")[k::n_chunks] for k in range(n_chunks)])
    chunks = [[pairs[i] for i in order[k : k + chunk_size]] for k in range(0, g, chunk_size)]
    if workers > 1 and len(chunks) > 1:
        # joblib's loky processes: started once per session and reused by later calls (a pool
        # per call would cost more than a call's work on a table of a few hundred grasps)
        from joblib import Parallel, delayed

        parts = Parallel(n_jobs=int(workers), backend="loky")(delayed(_chunk_metrics)(c, obj, config) for c in chunks)
    elif threads > 1 and len(chunks) > 1:
        with ThreadPoolExecutor(int(threads)) as ex:
            parts = list(ex.map(lambda chunk: _chunk_metrics(chunk, obj, config), chunks))
    else:
        parts = [_chunk_metrics(chunk, obj, config) for chunk in chunks]
    values = np.full((g, len(METRIC_NAMES)), NAN)
    closure = np.zeros(g, dtype=bool)
    reasons = [""] * g
    if parts:  # back into input order
        values[order] = np.concatenate([p[0] for p in parts])
        closure[order] = np.concatenate([p[2] for p in parts])
        for i, r in zip(order, (r for p in parts for r in p[1])):
            reasons[i] = r
    reasons = tuple(reasons)
    failed = int(np.isnan(values).all(axis=1).sum())
    fallback = np.full(g, obj.volume_fallback)  # every row, NaN rows included, as compute_metrics flags it
    return MetricsTable(frozen(values), reasons, frozen(fallback), frozen(closure), failed)
