"""The findings of goins-2016, decided from the numbers of a reproduction.

:func:`verdicts` reads an analysis summary (``run_analysis``'s ``summary.json``) and returns
one :class:`~grasplab.experiments.records.Verdict` (claim, holds, evidence) per finding the
paper states clearly. ``holds`` is True or False by the rule written next to each claim below
(and in docs/reproduce.md), or None when the run lacks the numbers (e.g. no training size of
300 in a quick run). The rules compare means as the paper does (it reports means ± SE and no
test between them); the evidence gives the SEs so a reader can judge the margin. Nothing here
knows how the numbers were made, and nothing about the simulation is tuned to make a claim
hold: a claim that does not hold is a result.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from grasplab.errors import GraspLabError
from grasplab.experiments.goins import paper
from grasplab.experiments.goins.records import ImprovementEntry
from grasplab.experiments.records import Verdict

__all__ = ["CLAIMS", "IMPROVEMENT_CLAIMS", "LINEARITY_TOLERANCE", "cumulative_variance_line_correlation",
           "improvement_verdicts", "verdicts"]

LINEARITY_TOLERANCE = 0.02
"""§4.2's "almost linear" holds when the correlation is within this of the paper's 0.97."""

#: Stable keys of the claims, in report order (tests and readers refer to them).
CLAIMS = (
    "some_significant", "paper_insignificant", "energy_best_metric", "gp_tpr5_beats_metrics",
    "gp_tpr10_beats_metrics", "gp_auc_beats_metrics", "gp_success5_beats_saxena", "significant_beats_all",
    "significant_best_subset", "pcs_raise_auc", "variance_spread", "energy_wins_small", "gp_overtakes_300",
    "transfers_to_new_objects",
)


#: Keys of the Table 5 claims (:func:`improvement_verdicts`), in report order.
IMPROVEMENT_CLAIMS = ("improvement_raises_score", "improvement_raises_success", "improvement_one_in_three")


def _v(key: str, claim: str, holds: bool | None, evidence: str) -> tuple[str, Verdict]:
    return key, Verdict(claim, None if holds is None else bool(holds), evidence)


def _in_order(decided: list[tuple[str, Verdict]], keys: tuple[str, ...]) -> list[Verdict]:
    """The verdicts of ``decided`` after checking they come in the order of ``keys`` (the order
    readers and tests rely on)."""
    got = tuple(k for k, _ in decided)
    if got != keys:
        raise GraspLabError(f"verdicts decided in the order {got}, expected {keys}")
    return [v for _, v in decided]


def _pm(mean: float, se: float) -> str:
    return f"{mean:.3f} ± {se:.3f}"


def cumulative_variance_line_correlation(explained_variance_ratio: Sequence[float]) -> float:
    """Pearson correlation of the cumulative variance explained with the 45° line (§4.2).

    Both run over k = 0..K components: (k / K, cumulative fraction explained by the first k,
    0 at k = 0); 1.0 means every component explains the same share.

    Args:
        explained_variance_ratio: (K,) fractions of the variance per component (K >= 2).

    Returns:
        The correlation, NaN for fewer than two components.
    """
    evr = np.asarray(explained_variance_ratio, dtype=float)
    if evr.size < 2 or not np.all(np.isfinite(evr)):
        return float("nan")
    cum = np.concatenate([[0.0], np.cumsum(evr) / evr.sum()])
    line = np.linspace(0.0, 1.0, evr.size + 1)
    return float(np.corrcoef(cum, line)[0, 1])


def _model(models: Mapping[str, dict], prefix: str) -> dict | None:
    return next((m for n, m in models.items() if n.startswith(prefix)), None)


def _tpr(entry: dict, level: str) -> tuple[float, float]:
    m, s = entry["tpr_at"][level]
    return float(m), float(s)


def _curves(summary: dict) -> tuple[dict | None, dict | None]:
    """(GP curve, threshold curve) of the learning-curve section."""
    curves = summary.get("learning_curves") or []
    gp = next((c for c in curves if c.get("kind") == "gp"), None)
    th = next((c for c in curves if c.get("kind") == "threshold"), None)
    if gp is None and th is None and len(curves) == 2:  # summaries written before "kind" existed
        gp, th = curves
    return gp, th


def verdicts(summary: dict) -> list[Verdict]:
    """The paper's findings decided from an analysis summary.

    Args:
        summary: ``run_analysis``'s summary dict: ``screen`` (per metric: ``metric``,
            ``p_value``, ``significant``, ``auc``, ``auc_se``, ``tpr_at``), ``models`` (Table 4:
            ``name``, ``auc``, ``auc_se``, ``tpr_at``, ``success_at``), ``settings.alpha``, and
            optionally ``pca``, ``learning_curves``, ``leave_one_group_out``.

    Returns:
        One :class:`~grasplab.experiments.records.Verdict` per entry of ``CLAIMS``, in that
        order; ``holds`` is None where the numbers it needs are missing.

    Raises:
        GraspLabError: ``summary`` lacks ``screen``, ``models`` or ``settings``.
    """
    missing = [k for k in ("screen", "models", "settings") if k not in summary]
    if missing:
        raise GraspLabError(f"verdicts: the analysis summary lacks {missing}; it needs screen, models, settings")
    out: list[tuple[str, Verdict]] = []
    alpha = float(summary["settings"].get("alpha", paper.TABLE3_ALPHA))
    screen = list(summary["screen"])
    by_metric = {s["metric"]: s for s in screen}
    n_sig = sum(bool(s["significant"]) for s in screen)
    models = {m["name"]: m for m in summary["models"]}
    sig = _model(models, "GP significant")
    allm = _model(models, "GP all")
    n_paper_sig = sum(p < paper.TABLE3_ALPHA for p, *_ in paper.TABLE3.values())

    # Table 3 / §4.1: t-tests separate only some metrics.
    out.append(_v("some_significant", f"only some of the metrics are significant (paper: {n_paper_sig} of 12)",
                  (0 < n_sig < len(screen)) if screen else None,
                  f"{n_sig} of {len(screen)} metrics have p <= {alpha:g}"))

    weak = [m for m, (p, *_) in paper.TABLE3.items() if p >= paper.TABLE3_ALPHA]
    names = ", ".join(paper.paper_metric_name(m) for m in weak)
    if all(m in by_metric for m in weak):
        ps = {m: float(by_metric[m]["p_value"]) for m in weak}
        out.append(_v("paper_insignificant", f"the metrics the paper found not significant ({names}) are not "
                      "significant here either", all(p > alpha for p in ps.values()),
                      "; ".join(f"{m}: p = {p:.3g} (paper {paper.TABLE3[m][0]:g})" for m, p in ps.items())))
    else:
        out.append(_v("paper_insignificant", f"the metrics the paper found not significant ({names}) are not "
                      "significant here either", None, "not all three metrics are in this table"))

    # §4.1: of the single metrics only grasp energy classifies well.
    if screen:
        best = max(screen, key=lambda s: s["auc"])
        energy = by_metric.get("grasp_energy")
        ev = f"best single-metric AUC: {best['metric']} {_pm(best['auc'], best.get('auc_se', np.nan))}"
        if energy is not None and best is not energy:
            ev += f"; grasp_energy {_pm(energy['auc'], energy.get('auc_se', np.nan))}"
        out.append(_v("energy_best_metric", "grasp energy is the best single metric by threshold AUC (paper: 0.79; "
                      "next best 0.65)", None if energy is None else best is energy, ev))
    else:
        out.append(_v("energy_best_metric", "grasp energy is the best single metric by threshold AUC (paper: 0.79; "
                      "next best 0.65)", None, "no metrics screened"))

    # §4.3, §5.1, Fig. 5: the GP against the best single metric.
    for key, level, claim in (
        ("gp_tpr5_beats_metrics", "0.05", f"the GP's TPR at 5 % FPR exceeds every single metric's (paper: "
                                          f"{paper.SEC51['gp_tpr']:.2f} vs energy {paper.SEC51['energy_tpr']:.2f})"),
        ("gp_tpr10_beats_metrics", "0.1", f"the GP's TPR at 10 % FPR exceeds every single metric's (Fig. 5: "
                                          f"{paper.FIG5['gp_tpr']:.2f} vs energy {paper.FIG5['energy_tpr']:.2f})"),
    ):
        if sig is None or not screen or level not in sig["tpr_at"]:
            out.append(_v(key, claim, None, "no GP on the significant metrics, or that FPR level was not evaluated"))
            continue
        top = max(screen, key=lambda s: _tpr(s, level)[0])
        g, b = _tpr(sig, level), _tpr(top, level)
        out.append(_v(key, claim, g[0] > b[0], f"{sig['name']}: {_pm(*g)}; best single metric at this FPR, "
                      f"{top['metric']}: {_pm(*b)}"))
    claim = "the GP's AUC exceeds every single metric's (paper: 0.81 vs energy 0.79)"
    if sig is not None and screen:
        best = max(screen, key=lambda s: s["auc"])
        out.append(_v("gp_auc_beats_metrics", claim, sig["auc"] > best["auc"],
                      f"{sig['name']}: {_pm(sig['auc'], sig['auc_se'])}; {best['metric']}: "
                      f"{_pm(best['auc'], best.get('auc_se', np.nan))}"))
    else:
        out.append(_v("gp_auc_beats_metrics", claim, None, "no GP on the significant metrics"))
    claim = (f"at 5 % FPR the GP's overall success TPR/(TPR+FPR) exceeds Saxena et al.'s "
             f"{100 * paper.SEC51['saxena_success']:.0f} % (paper: {100 * paper.SEC51['gp_success']:.0f} %)")
    if sig is not None and "0.05" in sig.get("success_at", {}):
        s5 = float(sig["success_at"]["0.05"])
        out.append(_v("gp_success5_beats_saxena", claim, s5 > paper.SEC51["saxena_success"],
                      f"{sig['name']}: {100 * s5:.1f} % (TPR@5 % {_tpr(sig, '0.05')[0]:.3f})"))
    else:
        out.append(_v("gp_success5_beats_saxena", claim, None, "no success rate at 5 % FPR"))

    # Table 4 / §4.3: the significant metrics are the best subset.
    claim = (f"using only the significant metrics beats using all twelve in AUC and TPR at 5 % FPR (paper: AUC "
             f"{paper.TABLE4[9][3]:.2f} vs {paper.TABLE4[12][3]:.2f}, TPR {paper.TABLE4[9][0]:.2f} vs "
             f"{paper.TABLE4[12][0]:.2f})")
    if sig is not None and allm is not None and 0 < n_sig < len(screen):
        a5, s5 = _tpr(allm, "0.05"), _tpr(sig, "0.05")
        out.append(_v("significant_beats_all", claim, sig["auc"] > allm["auc"] and s5[0] > a5[0],
                      f"AUC {sig['name']} {_pm(sig['auc'], sig['auc_se'])} vs {allm['name']} "
                      f"{_pm(allm['auc'], allm['auc_se'])}; TPR@5 % {_pm(*s5)} vs {_pm(*a5)}"))
    else:
        out.append(_v("significant_beats_all", claim, None, "not comparable: every metric (or none) is significant"))
    claim = "the GP on the significant metrics has the highest AUC of Table 4's subsets (1, 2, 3, significant, all)"
    if sig is not None and len(models) >= 2:
        top = max(models.values(), key=lambda m: m["auc"])
        out.append(_v("significant_best_subset", claim, top is sig,
                      "; ".join(f"{m['name']} {m['auc']:.3f}" for m in models.values())))
    else:
        out.append(_v("significant_best_subset", claim, None, "no Table 4 models"))

    # §4.2: PCA.
    pca = summary.get("pca")
    claim = (f"the GP's AUC rises from the first principal component to its maximum with more (paper: "
             f"{paper.PCA['auc_first_pc']:.2f} with PC1, {paper.PCA['auc_best']:.2f} with "
             f"{paper.PCA['best_n_components']})")
    if pca and len(pca.get("auc_mean", [])) >= 2:
        ks, auc, se = list(pca["n_components"]), np.asarray(pca["auc_mean"], float), np.asarray(pca["auc_se"], float)
        kbest = int(np.nanargmax(auc))
        out.append(_v("pcs_raise_auc", claim, bool(auc[kbest] > auc[0] + se[0]) if kbest > 0 else False,
                      f"PC1: {_pm(auc[0], se[0])}; maximum {auc[kbest]:.3f} with {ks[kbest]} of {ks[-1]} PCs "
                      "(holds when the maximum exceeds PC1's AUC by more than its SE)"))
    else:
        out.append(_v("pcs_raise_auc", claim, None, "fewer than two significant metrics: no PCA curve"))
    claim = (f"the variance is spread over all principal components: cumulative variance explained almost linear "
             f"(paper: correlation with the 45° line {paper.PCA['cumulative_variance_line_correlation']:.2f})")
    if pca and len(pca.get("explained_variance_ratio", [])) >= 2:
        r = cumulative_variance_line_correlation(pca["explained_variance_ratio"])
        lim = paper.PCA["cumulative_variance_line_correlation"] - LINEARITY_TOLERANCE
        evr = np.asarray(pca["explained_variance_ratio"], float)
        out.append(_v("variance_spread", claim, r >= lim,
                      f"correlation {r:.3f} (holds at >= {lim:.2f}); PC1 explains {100 * evr[0]:.0f} % of "
                      f"{evr.size} components"))
    else:
        out.append(_v("variance_spread", claim, None, "no PCA"))

    # Fig. 7, §4.3: learning curves.
    gp, th = _curves(summary)
    cross = paper.FIG7["crossover_grasps"]
    if gp is not None and th is not None:
        sizes = np.asarray(gp["sizes"], int)
        g, t = np.asarray(gp["auc_mean"], float), np.asarray(th["auc_mean"], float)
        ref = th.get("metric", th["name"])
        note = "" if "grasp_energy" in str(ref) else f" (the reference is {ref}, not grasp energy)"
        out.append(_v("energy_wins_small", "on the smallest sample set, energy thresholding beats the GP (Fig. 7)",
                      bool(t[0] > g[0]), f"{sizes[0]} training grasps: {th['name']} {_pm(t[0], th['auc_se'][0])}, "
                      f"GP {_pm(g[0], gp['auc_se'][0])}{note}"))
        big = sizes >= cross
        ahead = g > t
        stays = [int(s) for i, s in enumerate(sizes) if ahead[i:].all()]
        ev = (f"training sizes {sizes.tolist()}; GP AUC {np.round(g, 3).tolist()}; {th['name']} "
              f"{np.round(t, 3).tolist()}; GP ahead from {stays[0] if stays else 'nowhere'} on{note}")
        if not big.any():
            ev += f"; no training size >= {cross} in this run"
        out.append(_v("gp_overtakes_300", f"the GP overtakes energy thresholding above ~{cross} grasps (Fig. 7): "
                      f"ahead at every training size >= {cross}", bool(ahead[big].all()) if big.any() else None, ev))
    else:
        for key, c in (("energy_wins_small", "on the smallest sample set, energy thresholding beats the GP (Fig. 7)"),
                       ("gp_overtakes_300", f"the GP overtakes energy thresholding above ~{cross} grasps (Fig. 7)")):
            out.append(_v(key, c, None, "no learning curves"))

    # §6: the GP transfers to new objects without retraining.
    claim = ("the learned GP transfers to objects it was never trained on (§6): leave-one-object-out AUC above "
             "chance (0.5) on every object")
    groups = summary.get("leave_one_group_out")
    if groups:
        fin = [(g["group"], float(g["auc"])) for g in groups if g.get("auc") is not None and np.isfinite(g["auc"])]
        one_class = [g["group"] for g in groups if g.get("auc") is None or not np.isfinite(g["auc"])]
        ev = "; ".join(f"{k} {a:.2f}" for k, a in fin)
        if one_class:
            ev += f"; no AUC (one class only): {', '.join(one_class)}"
        out.append(_v("transfers_to_new_objects", claim, all(a > 0.5 for _, a in fin) if fin else None, ev))
    else:
        out.append(_v("transfers_to_new_objects", claim, None, "no leave-one-object-out run (no object column)"))
    return _in_order(out, CLAIMS)


def improvement_verdicts(improvement: Mapping[str, ImprovementEntry], method: str = "alg1") -> list[Verdict]:
    """Table 5's findings (§4.4, §5.3) decided from an improvement study's entries.

    The paper's search is Algorithm 1, so its entry decides; the other methods are quoted in
    the evidence. Rules: the mean GP score after is above the mean before; the mean shake
    success rate after is above the mean before (the evidence gives both 95 % intervals); and
    "only one grasp in three was improved": at most half of the seeds improve in success rate.

    Args:
        improvement: ``{method: entry}`` (``improvement_study``'s return value).
        method: the entry that decides.

    Returns:
        One :class:`~grasplab.experiments.records.Verdict` per entry of ``IMPROVEMENT_CLAIMS``;
        ``holds`` is None when ``method`` has no entry.
    """
    t5 = paper.TABLE5
    claims = {
        "improvement_raises_score": f"GP-guided search raises the mean GP score of low-scoring grasps (Table 5: "
                                    f"{t5['score_before']:.2f} → {t5['score_after']:.2f})",
        "improvement_raises_success": f"it raises their real success rate too (Table 5: {t5['success_before']:.2f} → "
                                      f"{t5['success_after']:.2f})",
        "improvement_one_in_three": "only about one grasp in three is improved (§5.3): at most half of the seeds "
                                    "gain in success rate",
    }
    e = improvement.get(method)
    if e is None:
        return [Verdict(c, None, f"no {method} entry in the improvement study") for c in claims.values()]

    def others(key: str) -> str:
        rest = [f"{m} {getattr(x, key):.3f}" for m, x in improvement.items() if m != method]
        return f" (other methods after: {', '.join(rest)})" if rest else ""

    def ci(lo_hi: tuple[float, float] | None) -> str:
        return f" [95 % CI {lo_hi[0]:.2f}, {lo_hi[1]:.2f}]" if lo_hi and np.all(np.isfinite(lo_hi)) else ""

    n = e.n
    out = [
        _v("improvement_raises_score", claims["improvement_raises_score"], e.score_after > e.score_before,
           f"{method} over {n} seeds: {e.score_before:.3f} → {e.score_after:.3f}{others('score_after')}"),
        _v("improvement_raises_success", claims["improvement_raises_success"], e.success_after > e.success_before,
           f"{method}: {e.success_before:.3f}{ci(e.success_before_ci95)} → {e.success_after:.3f}"
           f"{ci(e.success_after_ci95)}{others('success_after')}"),
        _v("improvement_one_in_three", claims["improvement_one_in_three"], e.improved <= n / 2,
           f"{method}: {e.improved} of {n} seeds improved in success rate"),
    ]
    return _in_order(out, IMPROVEMENT_CLAIMS)
