"""The twelve Table 1 metrics of every grasp in a table: autograsp, then grasplab.metrics.

``compute_grasp_metrics(grasps, hand, obj)`` closes each grasp kinematically
(:class:`grasplab.sim.autograsp.AutoGrasper`), builds the metrics' inputs from the closed hand
and the object, and adds the columns ``METRIC_NAMES`` plus ``metrics_reason`` and
``metrics_warning`` to the grasp table; with a :class:`~grasplab.metrics.PerturbationModel` it
also adds ``<metric>_mean`` / ``<metric>_std`` from grasps re-closed at perturbed hand poses
and frictions. :func:`run_metrics` is the ``grasplab metrics`` command: read, compute, write.

How the inputs are built (object frame, SI units):

* contacts: the autograsp contacts, with the contacts of one link that lie within
  ``merge_radius`` (2 mm) of each other merged (a link on the seam of two convex pieces reports
  two nearly coincident contacts; merging them moves the wrench space by O(2 mm) and halves the
  hull's cost); finger index from ``hand.fingers`` (the palm is -1);
* palm frame: the grasp's rotation; palm position: the grasp's position; fingertips: the
  ``<finger>_tip`` sites; joints: the closing joints with their (open, closed) limits; spread:
  the grasp's spread with ``hand.spread_range`` (None for a hand without spread);
* energy samples: points on the inner surfaces of the palm and the finger links with their
  outward normals (AutoGrasper's samples), each with its nearest object surface point (a dense
  surface sample, refined by projection onto the sampled face) and that face's outward normal;
* the object: :class:`~grasplab.metrics.ObjectGeometry` from the mesh; a mesh that is not
  watertight, or a user mesh with several bodies, uses the convex-hull fallback for the volume
  metrics and says so in ``metrics_warning`` (the built-in objects are unions of overlapping
  closed solids, which the winding-number sampler handles exactly).

Missing values: a grasp that touches nothing gets NaN in all twelve columns and
``metrics_reason = "no contacts"``; a preshape that penetrates the object or the table gets NaN
and ``"infeasible: ..."``; any other failure of one grasp becomes NaN with ``"error: ..."`` and
the rest of the table goes on (:func:`metrics_summary` counts each kind).
"""

from __future__ import annotations

import time
import zlib
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

from grasplab.errors import DataError, GraspLabError
from grasplab.geometry import ObjectModel, get_object
from grasplab.hands import GRASP_COLUMNS, Grasp, Hand, get_hand, read_grasps
from grasplab.metrics import (
    METRIC_NAMES,
    EnergySamples,
    GraspContacts,
    GraspMetrics,
    MetricsConfig,
    ObjectGeometry,
    PerturbationModel,
    compute_metrics,
    compute_metrics_batch,
    perturb_pose,
    robust_column_names,
    sample_perturbations,
    summarize,
)
from grasplab.sim.autograsp import AutograspParams, AutograspResult, AutoGrasper
from grasplab.util import Progress

__all__ = [
    "MetricsSummary",
    "ObjectSurface",
    "compute_grasp_metrics",
    "energy_samples",
    "grasp_contacts",
    "metrics_of_closed",
    "metrics_of_closed_many",
    "metrics_summary",
    "object_geometry",
    "run_metrics",
]

REASON = "metrics_reason"
WARNING = "metrics_warning"


@dataclass(frozen=True)
class MetricsSummary:
    """Counts over a metrics table.

    Attributes:
        n_grasps: rows. n_complete: rows with all twelve metrics defined.
        n_partial: rows with some metrics NaN (each explained in ``metrics_reason``).
        n_no_contact: grasps that touch nothing. n_infeasible: penetrating preshapes.
        n_error: grasps whose computation failed (the message is in ``metrics_reason``).
        n_volume_fallback: rows whose volume metrics used the convex-hull fallback.
        seconds: wall time of the computation (0 when summarising a table read back).
    """

    n_grasps: int
    n_complete: int
    n_partial: int
    n_no_contact: int
    n_infeasible: int
    n_error: int
    n_volume_fallback: int
    seconds: float = 0.0

    def __str__(self) -> str:
        rate = f", {self.n_grasps / self.seconds:.0f} grasps/s" if self.seconds > 0 else ""
        return (f"{self.n_grasps} grasps: {self.n_complete} complete, {self.n_partial} partial, "
                f"{self.n_no_contact} no contact, {self.n_infeasible} infeasible, {self.n_error} errors; "
                f"{self.n_volume_fallback} with the volume fallback{rate}")


def metrics_summary(table: pd.DataFrame, seconds: float = 0.0) -> MetricsSummary:
    """Count complete, partial, no-contact, infeasible and failed rows of a metrics table."""
    vals = table[list(METRIC_NAMES)].to_numpy(dtype=float)
    reason = table[REASON].fillna("").astype(str)
    allnan = np.isnan(vals).all(axis=1)
    anynan = np.isnan(vals).any(axis=1)
    warn = table[WARNING].fillna("").astype(str) if WARNING in table else pd.Series([""] * len(table))
    return MetricsSummary(
        n_grasps=len(table),
        n_complete=int((~anynan).sum()),
        n_partial=int((anynan & ~allnan).sum()),
        n_no_contact=int((reason == "no contacts").sum()),
        n_infeasible=int(reason.str.startswith("infeasible").sum()),
        n_error=int(reason.str.startswith("error").sum()),
        n_volume_fallback=int(warn.str.contains("volume fallback").sum()),
        seconds=float(seconds),
    )


def object_geometry(obj: ObjectModel, n_interior: int = 2048) -> tuple[ObjectGeometry, str]:
    """The metrics' view of an object, and the warning its rows carry ("" if none).

    A surface that is not watertight, or a user mesh of several bodies, gets the convex-hull
    fallback for the volume metrics (its interior cannot be sampled); the built-in objects are documented unions of
    overlapping closed solids, whose interior the winding-number sampler gets exactly.
    """
    mesh = obj.mesh
    watertight = bool(mesh.is_watertight)
    several = obj.n_bodies > 1 and obj.source != "builtin"
    closed = watertight and not several
    geo = ObjectGeometry(np.array(obj.vertices), np.array(obj.com), obj.principal_axes, np.array(obj.faces),
                         watertight=closed, n_interior=n_interior)
    warn = ""
    if geo.volume_fallback:
        why = "not watertight" if not watertight else f"{obj.n_bodies} bodies"
        warn = f"volume fallback: mesh {why}, volume metrics use its convex hull"
    return geo, warn


class ObjectSurface:
    """Nearest points on an object's surface, for the contact-energy samples.

    A dense, seeded surface sample (about one point per ``spacing`` squared, 4,000 to 150,000)
    in a KD-tree gives each query its nearest sample; the query is then projected onto the
    sampled triangle's plane, which is exact whenever the projection falls inside that triangle
    (error otherwise below the sample spacing).
    """

    def __init__(self, obj: ObjectModel, spacing: float = 0.0015, seed: int = 0):
        import trimesh

        mesh = obj.mesh
        count = int(np.clip(mesh.area / spacing**2, 4000, 150000))
        pts, face = trimesh.sample.sample_surface(mesh, count, seed=seed)
        self._tree = cKDTree(np.asarray(pts))
        self._pts = np.asarray(pts)
        normals = np.asarray(mesh.face_normals)
        if mesh.is_watertight and mesh.volume < 0:
            normals = -normals
        self._normals = normals[np.asarray(face)]

    def nearest(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(k, 3) nearest surface points [m] and (k, 3) outward unit normals there."""
        x = np.asarray(points, dtype=float).reshape(-1, 3)
        _, i = self._tree.query(x)
        s, n = self._pts[i], self._normals[i]
        proj = x - ((x - s) * n).sum(axis=1, keepdims=True) * n
        # keep the projection only where it stays close to the sample (inside its triangle)
        ok = np.linalg.norm(proj - s, axis=1) <= 0.003
        return np.where(ok[:, None], proj, s), n


def grasp_contacts(result: AutograspResult, hand: Hand) -> GraspContacts:
    """The metrics' :class:`GraspContacts` of a closed grasp (object frame)."""
    spread = spread_limits = None
    if hand.spread:
        lo, hi = hand.spread_range
        if hi > lo:
            spread, spread_limits = float(result.spread), (float(lo), float(hi))
    return GraspContacts(
        points=np.array(result.points), normals=np.array(result.normals), finger=np.array(result.finger),
        fingertips=np.array(result.fingertips), palm_position=np.array(result.palm_position),
        palm_frame=np.array(result.palm_frame), joint_values=np.array(result.joint_values),
        joint_limits=np.array(result.joint_limits), joint_finger=np.array(result.joint_finger),
        spread=spread, spread_limits=spread_limits,
    )


def energy_samples(result: AutograspResult, surface: ObjectSurface) -> EnergySamples | None:
    """The contact-energy input of a closed grasp (None when it has no sample points)."""
    if result.sample_points is None or len(result.sample_points) == 0:
        return None
    closest, onormal = surface.nearest(result.sample_points)
    return EnergySamples(np.array(result.sample_points), np.array(result.sample_normals), closest, onormal)


def _as_grasps(grasps, obj_name: str) -> tuple[list[Grasp], pd.DataFrame]:
    if isinstance(grasps, pd.DataFrame):
        rows = grasps.to_dict("records")
        out = []
        for i, r in enumerate(rows):
            out.append(Grasp.from_row({"grasp_id": i, "object": obj_name, "spread": 0.0, **r}, f"row {i + 1}"))
        return out, grasps.reset_index(drop=True).copy()
    gl = list(grasps)
    return gl, pd.DataFrame([g.to_row() for g in gl], columns=list(GRASP_COLUMNS))


def metrics_of_closed(result: AutograspResult, hand: Hand, geo: ObjectGeometry, surface: ObjectSurface,
                      config: MetricsConfig, merge_radius: float) -> GraspMetrics:
    """The twelve metrics of one grasp already closed by autograsp (NaN with a reason where it
    is infeasible or touches nothing). For callers that score many grasps of one object: build
    ``geo`` (:func:`object_geometry`) and ``surface`` (:class:`ObjectSurface`) once.

    Args:
        result: the closed grasp.
        hand: the hand it was closed with.
        geo: the object's geometry for the metrics.
        surface: the object's surface sample (grasp energy).
        config: metric parameters.
        merge_radius: [m] contacts closer than this merge into one.
    """
    if not result.feasible:
        return GraspMetrics.nan(result.reason, geo.volume_fallback)
    r = result.merged(merge_radius)
    if r.n_contacts == 0:
        return GraspMetrics.nan("no contacts", geo.volume_fallback)
    return compute_metrics(grasp_contacts(r, hand), geo, energy_samples(r, surface), config)


def metrics_of_closed_many(results: Sequence[AutograspResult | Exception], hand: Hand, geo: ObjectGeometry,
                           surface: ObjectSurface, config: MetricsConfig,
                           merge_radius: float) -> tuple[np.ndarray, list[str]]:
    """:func:`metrics_of_closed` of many closed grasps of one object, in one
    :func:`~grasplab.metrics.compute_metrics_batch` call (its array path is several times faster
    per grasp than one call each).

    Args:
        results: closed grasps (an entry may be the exception closing it raised).
        hand, geo, surface, config, merge_radius: as for :func:`metrics_of_closed`.

    Returns:
        values (n, 12) aligned with ``METRIC_NAMES`` (NaN rows for infeasible grasps, grasps
        without contacts and errors) and n reasons ("" when every value is defined).
    """
    n = len(results)
    values = np.full((n, len(METRIC_NAMES)), np.nan)
    reasons = [""] * n
    rows, contacts, energy = [], [], []
    for i, res in enumerate(results):
        try:
            if isinstance(res, Exception):
                raise res
            if not res.feasible:
                reasons[i] = res.reason
                continue
            r = res.merged(merge_radius)
            if r.n_contacts == 0:
                reasons[i] = "no contacts"
                continue
            contacts.append(grasp_contacts(r, hand))
            energy.append(energy_samples(r, surface))
            rows.append(i)
        except Exception as exc:  # noqa: BLE001 - one bad grasp never stops the table
            reasons[i] = f"error: {type(exc).__name__}: {exc}"
    if rows:
        table = compute_metrics_batch(contacts, geo, energy, config)
        values[rows] = table.values
        for i, why in zip(rows, table.reason):
            reasons[i] = why
    return values, reasons


def compute_grasp_metrics(
    grasps: Sequence[Grasp] | pd.DataFrame,
    hand: Hand,
    obj: ObjectModel,
    config: MetricsConfig = MetricsConfig(),
    robust: PerturbationModel | None = None,
    rng: np.random.Generator | None = None,
    *,
    params: AutograspParams = AutograspParams(),
    merge_radius: float = 0.002,
    grasper: AutoGrasper | None = None,
    progress: Progress | None = None,
) -> pd.DataFrame:
    """Add the twelve Table 1 metrics (and optionally their robust versions) to a grasp table.

    Args:
        grasps: :class:`~grasplab.hands.Grasp` objects, or a grasp table (columns
            ``GRASP_COLUMNS``; other columns are kept).
        hand: the hand (the simulator's model is closed kinematically).
        obj: the object every grasp holds.
        config: metric parameters (friction, cone edges, ...).
        robust: a perturbation model to add ``<metric>_mean`` and ``<metric>_std`` columns
            (each grasp re-closed at ``robust.n_samples`` perturbed poses and frictions), or None.
        rng: randomness of the perturbations (default ``np.random.default_rng(0)``). One draw
            from it seeds every grasp with its id, so a grasp's robust values do not depend on
            its position in the table.
        params: autograsp settings.
        merge_radius: [m] contacts of one link closer than this are merged (0: never).
        grasper: a prebuilt :class:`AutoGrasper` for this hand and object (else one is built).
        progress: ``progress("metrics", done, total)`` after each batch, in grasps.

    Returns:
        The grasp table with columns ``METRIC_NAMES``, ``metrics_reason``, ``metrics_warning``
        (and the robust columns), one row per grasp in input order. Never raises over one
        grasp: its row is NaN with the reason.
    """
    t0 = time.perf_counter()
    glist, table = _as_grasps(grasps, obj.name)
    n = len(glist)
    geo, warn = object_geometry(obj)
    surface = ObjectSurface(obj)
    ag = grasper if grasper is not None else AutoGrasper(hand, obj, params)
    values = np.full((n, len(METRIC_NAMES)), np.nan)
    reasons = [""] * n
    warnings = [warn] * n
    rob = np.full((n, 2 * len(METRIC_NAMES)), np.nan) if robust is not None else None
    base = int((rng if rng is not None else np.random.default_rng(0)).integers(2**62))
    for i0 in range(0, n, ag.batch):
        chunk = list(range(i0, min(n, i0 + ag.batch)))
        try:
            results = ag.close_many([glist[i] for i in chunk], samples=True)
        except GraspLabError:
            results = []
            for i in chunk:  # isolate the grasp that failed
                try:
                    results.append(ag.close_grasp(glist[i], samples=True))
                except Exception as exc:  # noqa: BLE001 - one bad grasp never stops the table
                    results.append(exc)
        values[chunk], why = metrics_of_closed_many(results, hand, geo, surface, config, merge_radius)
        for i, res, reason in zip(chunk, results, why):
            g = glist[i]
            reasons[i] = reason
            closed = not isinstance(res, Exception) and res.feasible
            if closed and not res.converged:
                warnings[i] = "; ".join(filter(None, [warnings[i], "autograsp did not converge"]))
            if closed and rob is not None:
                try:
                    rob[i] = _robust_row(g, hand, ag, geo, surface, config, robust, base, merge_radius)
                except Exception as exc:  # noqa: BLE001 - one bad grasp never stops the table
                    values[i] = np.nan
                    reasons[i] = f"error: {type(exc).__name__}: {exc}"
            if g.object != obj.name:
                warnings[i] = "; ".join(filter(None, [warnings[i], f"grasp names object {g.object!r}, computed on {obj.name!r}"]))
        if progress is not None:
            progress("metrics", chunk[-1] + 1, n)
    out = table.copy()
    for k, name in enumerate(METRIC_NAMES):
        out[name] = values[:, k]
    out[REASON] = reasons
    out[WARNING] = warnings
    if rob is not None:
        for k, name in enumerate(robust_column_names()):
            out[name] = rob[:, k]
    out.attrs["metrics_seconds"] = time.perf_counter() - t0
    return out


def _robust_row(g: Grasp, hand, ag: AutoGrasper, geo, surface, config, model: PerturbationModel, base: int,
                merge_radius: float) -> np.ndarray:
    rng = np.random.default_rng([base, zlib.crc32(g.id.encode())])
    draws = sample_perturbations(model, config.friction, rng)
    poses = []
    for t, rv in zip(draws.translations, draws.rotations):
        p, q = perturb_pose(g.position, g.quaternion, t, rv)
        poses.append((p, q, g.spread, g.preshape))
    rows = np.full((len(poses), len(METRIC_NAMES)), np.nan)
    for k, res in enumerate(ag.close_many(poses, samples=True)):
        try:
            rows[k] = metrics_of_closed(res, hand, geo, surface, replace(config, friction=float(draws.frictions[k])),
                                  merge_radius).values
        except GraspLabError:
            continue
    return summarize(rows).row()


def run_metrics(grasps_path: str | Path, hand: str | Hand, obj: str | ObjectModel, out: str | Path,
                robust: bool | PerturbationModel = False, seed: int = 0, units: str = "m",
                config: MetricsConfig = MetricsConfig(),
                progress: Progress | None = None) -> MetricsSummary:
    """``grasplab metrics GRASPS --hand H --object NAME|MESH --out TABLE [--robust]``.

    Args:
        grasps_path: grasp table (.csv or .parquet, ``GRASP_COLUMNS``).
        hand: hand name or description file (``grasplab.hands.get_hand``), or a Hand.
        obj: built-in object name or mesh path (``grasplab.geometry.get_object``), or an ObjectModel.
        out: output table (.csv or .parquet): the grasp table plus the metric columns.
        robust: True for the default :class:`PerturbationModel`, or a model; False for none.
        seed: seed of the perturbations.
        units: length unit of the grasp table's x, y, z.
        config: metric parameters.
        progress: ``progress("metrics", done, total)``, in grasps.

    Returns:
        The :class:`MetricsSummary` (the CLI prints it).

    Raises:
        GraspLabError: unreadable grasp table, unknown hand or object, bad output suffix.
    """
    h = get_hand(hand) if isinstance(hand, str) else hand
    o = get_object(obj) if isinstance(obj, (str, Path)) else obj
    out = Path(out)
    if out.suffix.lower() not in (".csv", ".parquet"):
        raise DataError(f"output table {str(out)!r}: suffix must be .csv or .parquet")
    grasps = read_grasps(grasps_path, units=units)
    model = robust if isinstance(robust, PerturbationModel) else (PerturbationModel() if robust else None)
    t0 = time.perf_counter()
    table = compute_grasp_metrics(grasps, h, o, config, model, np.random.default_rng(seed), progress=progress)
    secs = time.perf_counter() - t0
    if out.suffix.lower() == ".parquet":
        table.to_parquet(out, index=False)
    else:
        table.to_csv(out, index=False, float_format="%.17g")
    return metrics_summary(table, secs)
