"""What a goins reproduction will run: its sizes, objects, grasps and settings, resolved once.

:func:`plan_study` turns ``reproduce_goins``' arguments into a :class:`StudyPlan` (the
``settings.json`` content included) and :func:`open_folder` checks the run folder against it:
a folder holding a run is refused without ``resume`` and with other settings. :func:`load_design`
reads and checks grasps designed elsewhere (docs/reproduce.md, "Importing grasps").
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from grasplab.data import PAPER_COUNTS
from grasplab.errors import GraspLabError
from grasplab.experiments.goins.report import PAPER_OBJECT
from grasplab.geometry import BUILTIN_OBJECTS, ObjectModel, builtin_object
from grasplab.grasps import SAMPLER_SETTINGS
from grasplab.hands import Grasp, Hand, barrett_hand, read_grasps
from grasplab.sim import SceneParams
from grasplab.util import atomic_write

__all__ = ["FULL_IMPROVE", "QUICK", "StudyPlan", "grasp_counts", "load_design", "open_folder", "plan_study"]

QUICK = {"grasps": 180, "trials": 5, "repeats": 20, "curve_repeats": 5, "improve_seeds": 9, "improve_budget": 200}
"""What ``--quick`` reduces (full: Fig. 2's 522 grasps, 10 trials, 100 repeats, 20 curve repeats,
32 improvement seeds with a budget of 500 candidate evaluations each); the grasps keep Fig. 2's
proportions."""
FULL_IMPROVE = {"improve_seeds": 32, "improve_budget": 500}
"""Table 5's size: 32 seed grasps (goins-2016 §4.4); the budget is docs/search.md's default."""


@dataclass(frozen=True)
class StudyPlan:
    """A reproduction's resolved choices.

    Attributes:
        objects: built-in object names, in run order.
        counts: ``{object: grasps}`` to sample (or imported).
        design: imported grasps (None: sample).
        trials: shake trials per grasp.
        repeats: 80/20 splits of Tables 3 and 4.
        curve_repeats: splits per point of the PCA and learning curves.
        seed: seed of the sampler, the trials and the splits.
        workers: processes for sampling, trials and splits.
        hand: the BarrettHand.
        models: ``{object: ObjectModel}``.
        settings: the run's settings.json content (``improvement`` present where the Table 5
            study runs).
    """

    objects: tuple[str, ...]
    counts: Mapping[str, int]
    design: tuple[Grasp, ...] | None
    trials: int
    repeats: int
    curve_repeats: int
    seed: int
    workers: int
    hand: Hand
    models: Mapping[str, ObjectModel]
    settings: Mapping

    @property
    def improvement(self) -> Mapping | None:
        """The Table 5 study's settings (seeds, budget, methods, target, trials), None when off."""
        return self.settings.get("improvement")


def grasp_counts(objects, grasps: int | None, quick: bool) -> dict[str, int]:
    """Grasps per object: Fig. 2's counts, scaled so they sum to ``grasps`` (quick: QUICK's)."""
    if quick and grasps is None:
        grasps = QUICK["grasps"]
    base = {o: PAPER_COUNTS.get(PAPER_OBJECT.get(o, o), 58) for o in objects}
    if grasps is None:
        return base
    total = sum(base.values())
    return {o: max(2, round(c * grasps / total)) for o, c in base.items()}


def load_design(path: str | Path, objects: tuple[str, ...] | None = None, units: str = "m") -> list[Grasp]:
    """Grasps designed elsewhere, checked for a reproduction (docs/reproduce.md, "Importing grasps").

    Args:
        path: a grasp table (.csv or .parquet, columns ``GRASP_COLUMNS``): the hand frame (palm-face
            centre, +z the approach) in the built-in object's frame (centre of the resting face, z up).
        objects: the objects the run may use (default: every built-in object).
        units: unit of x, y, z ("m", "cm", "mm").

    Returns:
        The grasps, in file order.

    Raises:
        GraspLabError: an unreadable table or bad row (file, row, column named), no grasps, or an
            object that is not a built-in (or not among ``objects``), listing the valid names.
    """
    path = Path(path)
    grasps = read_grasps(path, units=units)
    if not grasps:
        raise GraspLabError(f"grasps file {str(path)!r} holds no grasps")
    valid = tuple(objects) if objects is not None else tuple(BUILTIN_OBJECTS)
    rows: dict[str, list[int]] = {}
    for i, g in enumerate(grasps):
        if g.object not in valid:
            rows.setdefault(g.object, []).append(i + 1)
    if rows:
        listed = "; ".join(f"{o!r} in rows {r[:5]}{' ...' if len(r) > 5 else ''}" for o, r in rows.items())
        raise GraspLabError(f"grasps file {str(path)!r}: unknown object {listed}; valid objects: {', '.join(valid)}")
    return grasps


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def plan_study(*, quick: bool = False, seed: int = 0, grasps: int | None = None, trials: int | None = None,
               repeats: int | None = None, curve_repeats: int | None = None, workers: int = 2,
               objects: tuple[str, ...] | None = None, grasps_file: str | Path | None = None,
               grasps_units: str = "m", improve: bool = True, improve_seeds: int | None = None,
               improve_budget: int | None = None) -> StudyPlan:
    """The plan of a reproduction (``reproduce_goins``' arguments, same meanings).

    Raises:
        GraspLabError: ``grasps`` given with ``grasps_file``, a bad grasps file, or an unknown object.
    """
    trials = trials if trials is not None else (QUICK["trials"] if quick else 10)
    repeats = repeats if repeats is not None else (QUICK["repeats"] if quick else 100)
    curve_repeats = curve_repeats if curve_repeats is not None else (QUICK["curve_repeats"] if quick else 20)
    design = None
    if grasps_file is not None:
        if grasps is not None:
            raise GraspLabError("give either grasps (a number to sample) or grasps_file (grasps to import), not both")
        design = load_design(grasps_file, objects, grasps_units)
        named = tuple(dict.fromkeys(g.object for g in design))  # in file order
        objects = named if objects is None else tuple(o for o in objects if o in named)
        counts = {o: sum(g.object == o for g in design) for o in objects}
    else:
        objects = tuple(objects) if objects is not None else tuple(BUILTIN_OBJECTS)
        unknown = [o for o in objects if o not in BUILTIN_OBJECTS]
        if unknown:
            raise GraspLabError(f"unknown objects {unknown}; valid: {', '.join(BUILTIN_OBJECTS)}")
        counts = grasp_counts(objects, grasps, quick)
    hand = barrett_hand()
    settings = {"quick": quick, "seed": seed, "objects": list(objects), "grasps_per_object": counts,
                "trials": trials, "repeats": repeats, "curve_repeats": curve_repeats, "workers": workers,
                "hand": hand.name, "protocol": "goins", "label_threshold": 0.8, "curve_metric": "grasp_energy",
                "scene": SceneParams().to_dict()}  # so a resume refuses trials of another contact model
    if improve:
        size = QUICK if quick else FULL_IMPROVE
        settings["improvement"] = {"seeds": improve_seeds or size["improve_seeds"],
                                   "budget": improve_budget or size["improve_budget"],
                                   "methods": ["alg1", "cmaes", "cem"], "target": 0.8, "trials": trials}
    if design is not None:
        settings.update(grasps_file=str(Path(grasps_file).resolve()), grasps_file_sha256=_sha256(Path(grasps_file)),
                        grasps_units=grasps_units)
    else:
        settings["sampler"] = SAMPLER_SETTINGS
    if quick:
        settings["quick_reduced"] = (f"grasps {sum(counts.values())} instead of 522 (Fig. 2), trials {trials} "
                                     f"instead of 10, repeats {repeats} instead of 100, curve repeats "
                                     f"{curve_repeats} instead of 20"
                                     + (f", improvement seeds {QUICK['improve_seeds']} instead of 32 with a budget "
                                        f"of {QUICK['improve_budget']} instead of 500" if improve else ""))
    return StudyPlan(objects=tuple(objects), counts=counts, design=tuple(design) if design is not None else None,
                     trials=trials, repeats=repeats, curve_repeats=curve_repeats, seed=seed, workers=workers, hand=hand,
                     models={o: builtin_object(o) for o in objects}, settings=settings)


def open_folder(out: Path, plan: StudyPlan, resume: bool) -> bool:
    """Check ``out`` against the plan and write its settings.json; True when a run is resumed.

    Raises:
        GraspLabError: a folder holding a run without ``resume``, or one holding a run with other
            settings (``workers`` aside).
    """
    out.mkdir(parents=True, exist_ok=True)
    settings_file = out / "settings.json"
    if settings_file.exists() and not resume:
        raise GraspLabError(f"{str(out)!r} already holds a reproduction; pass resume (--resume) to continue it, "
                            "or use a new folder")
    resume = resume and settings_file.exists()  # resuming a folder with no run in it starts afresh
    if resume:
        old = json.loads(settings_file.read_text())
        new = json.loads(json.dumps(plan.settings))
        if {k: v for k, v in old.items() if k != "workers"} != {k: v for k, v in new.items() if k != "workers"}:
            diff = sorted(k for k in set(old) | set(new) if k != "workers" and old.get(k) != new.get(k))
            raise GraspLabError(f"{str(out)!r} holds a run with other settings ({settings_file}: {diff} differ); "
                                "use a new folder")
    atomic_write(settings_file, lambda t: t.write_text(json.dumps(plan.settings, indent=1)))
    return resume
