"""`run_analysis` end to end on a small synthetic table: files, and numbers that agree."""

import json

import numpy as np
import pandas as pd
import pytest

from grasplab.data import PAPER_COUNTS, experience_from_frame, make_synthetic_experience
from grasplab.errors import EvaluateError
from grasplab.analysis import AnalysisSettings, run_analysis


@pytest.fixture(scope="module")
def analysis(tmp_path_factory):
    counts = {k: max(8, v // 4) for k, v in PAPER_COUNTS.items()}
    df = make_synthetic_experience(counts, seed=1)
    table = experience_from_frame(df, group="object")
    out = tmp_path_factory.mktemp("analysis")
    settings = AnalysisSettings(repeats=3, curve_repeats=2, seed=4, learning_sizes=(40, 80))
    stages = []
    result = run_analysis(table, settings, out, progress=lambda s, d, n: stages.append(s))
    return table, result, out, stages


@pytest.mark.slow
def test_writes_every_artifact(analysis):
    _, _, out, _ = analysis
    for name in ("metrics.csv", "gp.csv", "summary.json", "report.html", "roc.png", "learning_curve.png",
                 "pc_surface.png", "calibration.png", "metric_screen.png", "success_rates.png"):
        assert (out / name).stat().st_size > 0, name
    html = (out / "report.html").read_text()
    assert "data:image/png;base64," in html and 'src="http' not in html


@pytest.mark.slow
def test_tables_agree_with_summary_and_result(analysis):
    table, result, out, _ = analysis
    summary = json.loads((out / "summary.json").read_text())
    metrics = pd.read_csv(out / "metrics.csv")
    gp = pd.read_csv(out / "gp.csv")
    assert summary["table"]["rows"] == table.n_rows and summary["table"]["good"] == int(table.y.sum())
    assert set(metrics["metric"]) == set(table.feature_names)
    assert list(gp["model"])[: len(result.models)] == [m.name for m in result.models]
    for row, model in zip(summary["models"], result.models):
        assert row["auc"] == pytest.approx(model.roc.auc_mean)
        assert gp.loc[gp["model"] == model.name, "auc"].item() == pytest.approx(model.roc.auc_mean)
    assert summary["settings"]["seed"] == 4 and summary["versions"]["numpy"] == np.__version__
    assert set(summary["timings"]) >= {"screen", "gp_models", "report"}
    assert "binomial" in summary and "leave_one_group_out" in summary


@pytest.mark.slow
def test_models_beat_chance_and_stages_reported(analysis):
    _, result, _, stages = analysis
    assert all(m.roc.auc_mean > 0.6 for m in result.models)
    assert result.groups is not None and len(result.groups.groups) == 9
    assert {"PCA curve", "learning curve", "binomial GP"} <= set(stages)


@pytest.mark.slow
def test_same_seed_same_tables(analysis, tmp_path):
    table, result, out, _ = analysis
    again = run_analysis(table, AnalysisSettings(repeats=3, curve_repeats=2, seed=4, learning_sizes=(40, 80),
                                                 binomial=False), tmp_path)
    pd.testing.assert_frame_equal(pd.read_csv(out / "metrics.csv"), pd.read_csv(tmp_path / "metrics.csv"))
    for a, b in zip(result.models, again.models):
        np.testing.assert_array_equal(a.auc, b.auc)


@pytest.mark.slow
def test_learning_curve_reference_metric(analysis, tmp_path):
    table, result, out, _ = analysis
    summary = json.loads((out / "summary.json").read_text())
    assert [c["kind"] for c in summary["learning_curves"]] == ["gp", "threshold"]
    best = max(summary["screen"], key=lambda m: m["auc"])["metric"]
    assert summary["learning_curves"][1]["metric"] == result.curve_metric == best  # default: best AUC
    assert (out / "leave_one_group_out.csv").exists()
    with pytest.raises(EvaluateError, match="curve_metric 'nope' is not a feature.*grasp_energy"):
        run_analysis(table, AnalysisSettings(repeats=3, curve_repeats=2, curve_metric="nope"), tmp_path)
