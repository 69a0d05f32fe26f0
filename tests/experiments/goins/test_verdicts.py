"""The verdicts follow the numbers they are decided from: crafted analysis summaries flip each one."""

import copy

import numpy as np
import pytest

from grasplab.errors import GraspLabError
from grasplab.experiments.goins.verdicts import CLAIMS, cumulative_variance_line_correlation, verdicts
from grasplab.experiments.records import Verdict


def decided(summary) -> dict:
    out = verdicts(summary)
    assert all(isinstance(v, Verdict) for v in out) and len(out) == len(CLAIMS)
    assert [set(v.to_dict()) for v in out] == [{"claim", "holds", "evidence"}] * len(CLAIMS)
    assert [Verdict.from_dict(v.to_dict()) for v in out] == out  # the JSON form round-trips
    return dict(zip(CLAIMS, (v.holds for v in out)))


def test_the_papers_own_numbers_make_every_finding_hold(paper_summary):
    assert decided(paper_summary) == {k: True for k in CLAIMS}


def _metric(s, name):
    return next(m for m in s["screen"] if m["metric"] == name)


def _gp(s, prefix):
    return next(m for m in s["models"] if m["name"].startswith(prefix))


@pytest.mark.parametrize("key, change", [
    ("some_significant", lambda s: [m.update(significant=True, p_value=1e-3) for m in s["screen"]]),
    ("some_significant", lambda s: [m.update(significant=False, p_value=0.5) for m in s["screen"]]),
    ("paper_insignificant", lambda s: _metric(s, "epsilon").update(p_value=0.01, significant=True)),
    ("energy_best_metric", lambda s: _metric(s, "skewness").update(auc=0.9)),
    ("gp_tpr5_beats_metrics", lambda s: _metric(s, "finger_limit")["tpr_at"].update({"0.05": [0.5, 0.01]})),
    ("gp_tpr10_beats_metrics", lambda s: _gp(s, "GP significant")["tpr_at"].update({"0.1": [0.40, 0.01]})),
    ("gp_auc_beats_metrics", lambda s: _gp(s, "GP significant").update(auc=0.78)),
    ("gp_success5_beats_saxena", lambda s: _gp(s, "GP significant")["success_at"].update({"0.05": 0.80})),
    ("significant_beats_all", lambda s: _gp(s, "GP all").update(auc=0.85)),
    ("significant_beats_all", lambda s: _gp(s, "GP all")["tpr_at"].update({"0.05": [0.40, 0.01]})),
    ("significant_best_subset", lambda s: _gp(s, "GP top 3").update(auc=0.9)),
    ("pcs_raise_auc", lambda s: s["pca"].update(auc_mean=[0.82, 0.81, 0.8, 0.8, 0.8, 0.8, 0.8, 0.8, 0.8])),
    ("pcs_raise_auc", lambda s: s["pca"].update(auc_mean=[0.80, 0.805, 0.8, 0.8, 0.8, 0.8, 0.8, 0.8, 0.8])),
    ("variance_spread", lambda s: s["pca"].update(explained_variance_ratio=[0.8] + [0.025] * 8)),
    ("energy_wins_small", lambda s: s["learning_curves"][0]["auc_mean"].__setitem__(0, 0.8)),
    ("gp_overtakes_300", lambda s: s["learning_curves"][0]["auc_mean"].__setitem__(4, 0.78)),
    ("transfers_to_new_objects", lambda s: s["leave_one_group_out"][1].update(auc=0.45)),
])
def test_each_finding_flips_with_its_numbers(key, change, paper_summary):
    s = paper_summary
    change(s)
    assert decided(s)[key] is False


@pytest.mark.parametrize("key, change", [
    ("gp_overtakes_300", lambda s: [c.update(sizes=[25, 50, 80], auc_mean=c["auc_mean"][:3], auc_se=c["auc_se"][:3])
                                    for c in s["learning_curves"]]),
    ("energy_wins_small", lambda s: s.pop("learning_curves")),
    ("pcs_raise_auc", lambda s: s.pop("pca")),
    ("variance_spread", lambda s: s.pop("pca")),
    ("transfers_to_new_objects", lambda s: s.pop("leave_one_group_out")),
    ("significant_beats_all", lambda s: [m.update(significant=True) for m in s["screen"]]),
])
def test_missing_numbers_leave_a_finding_undecided(key, change, paper_summary):
    s = paper_summary
    change(s)
    assert decided(s)[key] is None


def test_evidence_quotes_the_numbers(paper_summary):
    s = paper_summary
    _gp(s, "GP significant")["tpr_at"]["0.05"] = [0.1234, 0.0456]
    text = verdicts(s)[CLAIMS.index("gp_tpr5_beats_metrics")].evidence
    assert "0.123 ± 0.046" in text and "grasp_energy" in text


def test_reference_other_than_energy_is_said(paper_summary):
    s = paper_summary
    s["learning_curves"][1].update(name="skewness threshold", metric="skewness")
    assert "not grasp energy" in verdicts(s)[CLAIMS.index("gp_overtakes_300")].evidence


def test_incomplete_summary_is_an_error():
    with pytest.raises(GraspLabError, match="lacks"):
        verdicts({"screen": []})


def test_line_correlation():
    assert cumulative_variance_line_correlation([0.25] * 4) == pytest.approx(1.0)
    assert cumulative_variance_line_correlation([0.9, 0.05, 0.05]) < 0.9
    assert np.isnan(cumulative_variance_line_correlation([1.0]))


def test_paper_like_is_not_mutated_by_verdicts(paper_summary):
    s = paper_summary
    before = copy.deepcopy(s)
    verdicts(s)
    assert s == before
