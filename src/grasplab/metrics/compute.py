"""All twelve Table 1 metrics of a grasp at once: ``compute_metrics`` and its batch form.

The result is a frozen :class:`GraspMetrics` with one field per column of ``METRIC_NAMES`` (in
that order), a reason for every NaN, and the volume-fallback flag. A grasp without contacts gets
NaN everywhere with a reason, never zeros. :func:`compute_metrics_batch` never stops over one bad
grasp: invalid input becomes a NaN row with the error message as its reason.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, fields

import numpy as np

from grasplab.errors import MetricsError
from grasplab.metrics import kinematic as K
from grasplab.metrics._validate import finite_scalar, frozen
from grasplab.metrics.energy import GRASPIT_ALIGNMENT_WEIGHT, GRASPIT_LENGTH_UNIT, grasp_energy
from grasplab.metrics.inputs import EnergySamples, GraspContacts, ObjectGeometry
from grasplab.metrics.names import METRIC_NAMES
from grasplab.metrics.wrench import wrench_space_checked

__all__ = ["MetricsConfig", "GraspMetrics", "MetricsTable", "compute_metrics", "compute_metrics_batch"]

NAN = float("nan")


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
        reasons.append("finger_extension, finger_limit: no finger joints given")
    spread = K.finger_spread(contacts.spread, contacts.spread_limits)
    if np.isnan(spread):
        reasons.append("finger_spread: the hand has no spread joint")

    region = K.grasp_region_points(contacts.fingertips, pts, contacts.palm_position, approach)
    enclosed = K.volume_enclosed(obj.interior_points, region, x_sorted=True)
    if obj.interior_points.shape[0] == 0:
        enclosed = NAN
        reasons.append("volume_enclosed: the object has no volume to sample")

    scale = config.torque_scale if config.torque_scale is not None else obj.max_radius
    ws = wrench_space_checked(pts, contacts.normals, config.friction, config.edges, scale, obj.center_of_mass)

    if energy is None:
        e = NAN
        reasons.append("grasp_energy: no hand sample points given")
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
    except (MetricsError, ValueError, FloatingPointError, np.linalg.LinAlgError) as exc:
        return GraspMetrics.nan(f"invalid input: {exc}", obj.volume_fallback)


# Worker-process state: the object and config are sent once per worker, not once per chunk.
_WORKER: dict[str, object] = {}


def _worker_init(obj: ObjectGeometry, config: MetricsConfig) -> None:
    _WORKER["obj"], _WORKER["config"] = obj, config


def _worker_chunk(chunk: list[tuple[GraspContacts | Exception | None, EnergySamples | None]]) -> list[GraspMetrics]:
    obj, config = _WORKER["obj"], _WORKER["config"]
    return [_safe_metrics(c, obj, e, config) for c, e in chunk]  # type: ignore[arg-type]


def _pool_context() -> multiprocessing.context.BaseContext:
    """Where worker processes come from: ``forkserver`` where the platform has it, else ``spawn``.

    Neither forks the caller's live process (its BLAS threads, a MuJoCo model). The forkserver is
    a fresh interpreter started by the first pool (about a second, importing grasplab.metrics
    once); every later pool forks its workers from it instead of starting new interpreters
    (a pool of 2 in 0.3-0.4 s instead of 1.9-2.6 s on the loaded 2-core machine, BENCHMARKS.md).
    """
    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(["grasplab.metrics.compute"])
        return ctx
    return multiprocessing.get_context("spawn")


def compute_metrics_batch(
    contacts: Sequence[GraspContacts | Exception | None],
    obj: ObjectGeometry,
    energy: Sequence[EnergySamples | None] | None = None,
    config: MetricsConfig = MetricsConfig(),
    workers: int = 1,
    chunk_size: int = 64,
) -> MetricsTable:
    """:func:`compute_metrics` over many grasps of one object; one bad grasp never stops the rest.

    Args:
        contacts: g grasps; an entry may also be None (no closing result: "no contacts") or an
            exception the caller caught while building it (its message becomes the reason), so a
            loader can pass on what failed without a crash.
        obj: the object all grasps hold.
        energy: g energy inputs (entries may be None), or None for none at all.
        config: metric parameters.
        workers: processes to spread the grasps over (1 = this process). The hulls dominate
            the time and qhull holds the GIL, so processes, not threads. The first pool of a
            session starts a fork server (about a second); later calls get their workers from it
            in milliseconds (see :func:`_pool_context`).
        chunk_size: grasps per task sent to a worker.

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
    pairs = [(c, None if energy is None else energy[i]) for i, c in enumerate(contacts)]
    if workers == 1 or g <= chunk_size:
        results = [_safe_metrics(c, obj, e, config) for c, e in pairs]
    else:
        chunks = [pairs[i : i + chunk_size] for i in range(0, g, chunk_size)]
        with ProcessPoolExecutor(int(workers), mp_context=_pool_context(), initializer=_worker_init,
                                 initargs=(obj, config)) as ex:
            results = [m for part in ex.map(_worker_chunk, chunks) for m in part]
    values = np.full((g, len(METRIC_NAMES)), np.nan)
    fallback = np.zeros(g, dtype=bool)
    closure = np.zeros(g, dtype=bool)
    for i, m in enumerate(results):
        values[i] = m.values
        fallback[i] = m.volume_fallback
        closure[i] = m.force_closure
    failed = int(np.isnan(values).all(axis=1).sum())
    return MetricsTable(frozen(values), tuple(m.reason for m in results), frozen(fallback), frozen(closure), failed)
