"""The grasp sampler and the end-to-end goins reproduction (tiny: real MuJoCo, metrics and GP)."""

import json
import shutil
import subprocess
import sys
import textwrap

import numpy as np
import pandas as pd
import pytest

from grasplab.errors import GraspLabError
from grasplab.experiments.goins.records import StudySummary
from grasplab.experiments.goins.study import load_design, reproduce_goins
from grasplab.experiments.goins.verdicts import IMPROVEMENT_CLAIMS, improvement_verdicts, verdicts
from grasplab.geometry import builtin_object
from grasplab.grasps import sample_grasps
from grasplab.hands import barrett_hand
from grasplab.sim.autograsp import AutoGrasper

TINY = dict(seed=0, grasps=30, trials=2, repeats=3, curve_repeats=2, objects=("martini_glass", "soap_dispenser"),
            improve_seeds=2, improve_budget=30)
TABLES = ("experience.csv", "analysis/metrics.csv", "analysis/gp.csv", "paper_table3.csv", "paper_table4.csv",
          "paper_sample.csv", "paper_numbers.csv", "verdicts.csv", "leave_one_object_out.csv")


@pytest.fixture(scope="module")
def hand():
    return barrett_hand()


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """One tiny reproduction, uninterrupted, with two workers."""
    out = tmp_path_factory.mktemp("goins") / "run"
    return out, reproduce_goins(out, workers=2, **TINY)


@pytest.mark.slow
def test_sampler_is_deterministic_and_collision_free(hand):
    obj = builtin_object("soda_can")
    a = sample_grasps(obj, hand, 6, seed=3)
    b = sample_grasps(obj, hand, 6, seed=3)
    c = sample_grasps(obj, hand, 6, seed=4)
    assert len(a) == 6 and [g.id for g in a] == [f"soda_can-{k}" for k in range(6)]
    assert all(np.array_equal(x.position, y.position) and np.array_equal(x.quaternion, y.quaternion)
               and x.spread == y.spread for x, y in zip(a, b))
    assert not all(np.array_equal(x.position, y.position) for x, y in zip(a, c))
    ag = AutoGrasper(hand, obj)
    assert np.all(ag.clearance(a) > 0.0)
    assert all(ag.close_grasp(g).feasible for g in a)
    lo, hi = hand.spread_range
    assert all(lo <= g.spread <= hi for g in a)


@pytest.mark.slow
def test_every_stage_writes_consistent_artifacts(run):
    out, s = run
    for name in ("grasps.parquet", "metrics.parquet", "summary.json", "analysis/summary.json", "report.html",
                 "analysis/report.html", "sim/martini_glass/_run.json", "figures/table4_auc.png",
                 "figures/fig5_operating_points.png", "figures/fig7_vs_paper.png", *TABLES):
        assert (out / name).stat().st_size > 0, name
    disk = json.loads((out / "summary.json").read_text())
    assert isinstance(s, StudySummary) and disk == json.loads(json.dumps(s.to_dict(), default=float))
    assert StudySummary.from_dict(disk).to_dict() == disk  # summary.json reads back to the same record
    assert set(disk["timings"]) == {"sample", "metrics", "simulate", "table", "analysis", "improvement", "report"}
    assert disk["skipped"] == []

    # % good from the trial rows themselves, independently of the experience table
    trials = pd.concat([pd.read_parquet(p) for p in sorted((out / "sim").glob("*/shard-*.parquet"))])
    assert len(trials) == 2 * disk["sample"]["grasps_sampled"]
    exp = pd.read_csv(out / "experience.csv")
    ran = trials[trials["outcome"].isin(["success", "failure"]) & trials["grasp_id"].isin(exp["grasp_id"])]
    rate = ran.groupby("grasp_id")["outcome"].agg(lambda o: (o == "success").mean())
    pct = 100 * (rate >= 0.8).mean()
    assert disk["sample"]["percent_good"] == pytest.approx(pct)
    assert disk["sample"]["grasps_sampled"] == len(exp) + disk["sample"]["excluded_no_trials"] + \
        disk["sample"]["excluded_nan_metrics"]
    sample = pd.read_csv(out / "paper_sample.csv").set_index("object")
    assert sample.loc["all", "percent_good_sim"] == pytest.approx(pct)
    assert sample.loc["all", "percent_good_paper"] == 72.0
    html = (out / "report.html").read_text()
    assert f"{pct:.1f} % good (paper 72 %)" in html
    assert "data:image/png;base64," in html and 'src="http' not in html

    # the report's tables are the analysis's numbers
    analysis = json.loads((out / "analysis" / "summary.json").read_text())
    t3 = pd.read_csv(out / "paper_table3.csv").set_index("metric")
    m3 = pd.read_csv(out / "analysis" / "metrics.csv").set_index("metric")
    np.testing.assert_allclose(t3.loc[m3.index, "p_sim"], m3["p_value"])
    np.testing.assert_allclose(t3.loc[m3.index, "auc_sim"], m3["auc"])
    t4 = pd.read_csv(out / "paper_table4.csv")
    gp = pd.read_csv(out / "analysis" / "gp.csv").set_index("model")
    np.testing.assert_allclose(t4["auc_sim"], gp.loc[t4["model_sim"], "auc"])
    assert list(t4["auc_paper"]) == [0.65, 0.71, 0.78, 0.81, 0.80]
    loo = pd.read_csv(out / "leave_one_object_out.csv")
    assert set(loo["object"]) == set(TINY["objects"])

    # the improvement stage ran (Table 5): every method on the same seeds, shake-tested
    imp = json.loads((out / "improvement" / "improvement.json").read_text())["improvement"]
    assert disk["improvement"] == imp and set(imp) == {"alg1", "cmaes", "cem"}
    assert {e["n"] for e in imp.values()} == {2}
    assert all(e["mean_evaluations"] <= TINY["improve_budget"] for e in imp.values())
    t5 = pd.read_csv(out / "paper_table5.csv")
    np.testing.assert_allclose(t5["alg1"][:5], [imp["alg1"][k] for k in
                                                ("n", "score_before", "score_after", "success_before", "success_after")])
    assert "Table 5" in html and "Not run" not in html.split("Table 5")[1].split("Beyond the paper")[0]

    # the verdicts are those of the analysis and study numbers, in the summary, the CSV and the page
    assert disk["verdicts"] == [v.to_dict() for v in verdicts(analysis) + improvement_verdicts(s.improvement)]
    assert len(disk["verdicts"]) == len(verdicts(analysis)) + len(IMPROVEMENT_CLAIMS)
    v = pd.read_csv(out / "verdicts.csv", keep_default_na=False)
    assert list(v["claim"]) == [d["claim"] for d in disk["verdicts"]]
    n_hold = sum(d["holds"] is True for d in disk["verdicts"])
    assert f"{n_hold} of {len(disk['verdicts'])} claims hold." in html
    assert html.count("&#10004; holds") == n_hold


@pytest.mark.slow
def test_rerun_refuses_then_resumes_everything(run):
    out, s = run
    with pytest.raises(GraspLabError, match="already holds"):
        reproduce_goins(out, workers=2, **TINY)
    with pytest.raises(GraspLabError, match="other settings"):
        reproduce_goins(out, workers=2, resume=True, **{**TINY, "trials": 3})
    again = reproduce_goins(out, resume=True, workers=2, **TINY)
    assert again.skipped == ("sample", "metrics", "simulate", "table", "analysis", "improvement")
    assert again.sample == s.sample and again.verdicts == s.verdicts and again.improvement == s.improvement


@pytest.mark.slow
def test_improvement_section_and_verdicts_follow_the_study(run, tmp_path):
    """A finished study's improvement.json is what the summary, Table 5 and its verdicts show."""
    out = tmp_path / "copy"
    shutil.copytree(run[0], out)
    entry = {"n": 8, "score_before": 0.3, "score_after": 0.6, "success_before": 0.5, "success_after": 0.45, "improved": 2}
    (out / "improvement" / "improvement.json").write_text(json.dumps({"improvement": {"alg1": entry}}))
    s = reproduce_goins(out, resume=True, workers=2, **TINY)
    html = (out / "report.html").read_text()
    assert s.to_dict()["improvement"] == {"alg1": entry} and "Not run: this run" not in html
    t5 = pd.read_csv(out / "paper_table5.csv")
    np.testing.assert_allclose(t5["paper"], [32, 0.39, 0.68, 0.61, 0.83, 1 / 3])
    np.testing.assert_allclose(t5["alg1"], [8, 0.3, 0.6, 0.5, 0.45, 0.25])
    assert [v.holds for v in s.verdicts[-3:]] == [True, False, True]  # score up, success down, 2 of 8


@pytest.mark.slow
def test_improvement_that_cannot_run_is_reported_not_hidden(run, tmp_path, monkeypatch):
    from grasplab.errors import SearchError
    from grasplab.experiments.goins import study as rp

    def no_seeds(*a, **k):
        raise SearchError("improvement_study: no grasp scores below the target 0.8 (of 30 scored)")

    monkeypatch.setattr(rp, "improvement_study", no_seeds)
    out = tmp_path / "copy"
    shutil.copytree(run[0], out)
    shutil.rmtree(out / "improvement")
    s = reproduce_goins(out, resume=True, workers=2, **TINY)
    assert s.improvement is None and "no grasp scores below" in s.improvement_error
    assert "improvement" not in json.loads((out / "summary.json").read_text())
    assert "Not run: improvement_study: no grasp scores below" in (out / "report.html").read_text()


KILLER = textwrap.dedent("""
    import os, signal, sys
    from grasplab.experiments.goins.study import reproduce_goins

    def progress(stage, done, total):
        if stage == "trials" and 0 < done < total:  # the first object's trials are on disk: die mid-stage
            os.kill(os.getpid(), signal.SIGKILL)

    reproduce_goins(sys.argv[1], workers=1, progress=progress, **{tiny})
""")


@pytest.mark.slow
def test_killed_mid_stage_resumes_to_the_same_tables(run, tmp_path):
    """SIGKILL in the trials stage, rerun with resume: the same tables as the uninterrupted run
    (which also shows that the same seed gives the same tables, with 1 or 2 workers)."""
    ref, _ = run
    out = tmp_path / "killed"
    proc = subprocess.run([sys.executable, "-c", KILLER.format(tiny=repr(TINY)), str(out)], capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == -9, proc.stderr[-2000:]
    assert not (out / "sim" / "done.json").exists() and not (out / "summary.json").exists()
    assert list((out / "sim" / "martini_glass").glob("shard-*.parquet"))  # some trials were kept
    s = reproduce_goins(out, resume=True, workers=2, **TINY)
    assert s.skipped == ("sample", "metrics")
    for name in TABLES:
        pd.testing.assert_frame_equal(pd.read_csv(out / name), pd.read_csv(ref / name), obj=name)


@pytest.mark.slow
def test_imported_grasps_run_like_sampled_ones(run, tmp_path):
    """The sampled grasps written as a grasp table and imported: the same experience, bit for bit."""
    ref, _ = run
    g = pd.read_parquet(ref / "grasps.parquet")
    path = tmp_path / "design.csv"
    g.to_csv(path, index=False, float_format="%.17g")
    out = tmp_path / "imported"
    s = reproduce_goins(out, grasps_file=path, workers=2,
                        **{k: v for k, v in TINY.items() if k not in ("grasps", "objects")})
    assert s.settings["objects"] == list(TINY["objects"]) and "sampler" not in s.settings
    assert s.settings["grasps_per_object"] == {"martini_glass": 15, "soap_dispenser": 15}
    pd.testing.assert_frame_equal(pd.read_csv(out / "experience.csv"), pd.read_csv(ref / "experience.csv"))
    assert "Grasps imported from" in (out / "report.html").read_text()
    # the same table in millimetres reads as the same poses
    g[["x", "y", "z"]] *= 1000.0
    g.to_csv(tmp_path / "design_mm.csv", index=False, float_format="%.17g")
    mm, m = load_design(tmp_path / "design_mm.csv", units="mm"), load_design(path)
    np.testing.assert_allclose([x.position for x in mm], [x.position for x in m], rtol=0, atol=1e-12)


def test_bad_grasp_files_are_refused_clearly(tmp_path):
    good = "grasp_id,object,x,y,z,qw,qx,qy,qz,spread\n"
    cases = {
        "unknown.csv": (good + "g1,teapot,0,0,0.3,1,0,0,0,0\ng2,soda_can,0,0,0.3,1,0,0,0,0\n", r"unknown object 'teapot' "
                        r"in rows \[1\].*valid objects: .*soda_can"),
        "nocol.csv": ("grasp_id,object,x,y,z,qw,qx,qy,qz\ng1,soda_can,0,0,0.3,1,0,0,0\n", r"lacks columns \['spread'\]"),
        "text.csv": (good + "g1,soda_can,0,zero,0.3,1,0,0,0,0\n", r"row 1 \(grasp 'g1'\).*non-numeric"),
        "dup.csv": (good + "g1,soda_can,0,0,0.3,1,0,0,0,0\ng1,soda_can,0,0,0.3,1,0,0,0,0\n", "duplicate grasp id"),
        "empty.csv": (good, "holds no grasps"),
        "euler.csv": (good + "g1,soda_can,0,0,0.3,0,1.57,0,0,0\n", "norm"),
    }
    for name, (text, match) in cases.items():
        (tmp_path / name).write_text(text)
        with pytest.raises(GraspLabError, match=match):
            load_design(tmp_path / name)
    with pytest.raises(GraspLabError, match="not both"):
        reproduce_goins(tmp_path / "x", grasps=10, grasps_file=tmp_path / "unknown.csv")
    with pytest.raises(GraspLabError, match=r"'soda_can' in rows \[2\].*valid objects: teapot_like, pitcher"):
        load_design(tmp_path / "unknown.csv", objects=("teapot_like", "pitcher"))


def test_cli_reports_a_bad_grasp_file_in_one_line(tmp_path, capsys):
    from grasplab.cli import main

    bad = tmp_path / "bad.csv"
    bad.write_text("grasp_id,object,x,y,z,qw,qx,qy,qz,spread\ng1,teapot,0,0,0.3,1,0,0,0,0\n")
    assert main(["reproduce", "goins", "--grasps-file", str(bad), "--out", str(tmp_path / "o")]) == 1
    err = " ".join(capsys.readouterr().err.split())  # rich wraps long lines
    assert "unknown object 'teapot'" in err and "Traceback" not in err
