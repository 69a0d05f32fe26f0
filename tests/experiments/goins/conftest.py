"""Shared fixtures of the experiments tests."""

import pytest

from grasplab.experiments.goins import paper
from grasplab.metrics import METRIC_NAMES


def _entry(auc, tpr5, tpr10, tpr15=None, se=0.01):
    tpr15 = tpr10 if tpr15 is None else tpr15
    return {"auc": auc, "auc_se": se, "tpr_at": {"0.05": [tpr5, se], "0.1": [tpr10, se], "0.15": [tpr15, se]},
            "success_at": {"0.05": tpr5 / (tpr5 + 0.05), "0.1": tpr10 / (tpr10 + 0.1), "0.15": tpr15 / (tpr15 + 0.15)}}


def paper_like() -> dict:
    """An analysis summary holding the paper's own numbers: every finding should hold."""
    screen = []
    for m in METRIC_NAMES:
        p, auc, tpr10, _ = paper.TABLE3[m]
        tpr5 = paper.SEC51["energy_tpr"] if m == "grasp_energy" else tpr10 / 2
        screen.append({"metric": m, "p_value": p, "significant": p <= 0.05, "direction": "larger",
                       **_entry(auc, tpr5, tpr10)})
    models = []
    for n, (t5, t10, t15, auc) in paper.TABLE4.items():
        name = {9: "GP significant (9)", 12: "GP all 12"}.get(n, f"GP top {n}")
        models.append({"name": name, **_entry(auc, t5, t10, t15)})
    return {
        "settings": {"alpha": 0.05},
        "screen": screen,
        "models": models,
        "pca": {"explained_variance_ratio": [0.2, 0.15, 0.13, 0.11, 0.1, 0.09, 0.08, 0.08, 0.06],
                "n_components": list(range(1, 10)),
                "auc_mean": [0.76, 0.79, 0.81, 0.82, 0.82, 0.81, 0.81, 0.81, 0.81], "auc_se": [0.01] * 9},
        "learning_curves": [
            {"name": "GP (significant)", "kind": "gp", "sizes": [25, 100, 200, 300, 417],
             "auc_mean": [0.6, 0.7, 0.76, 0.8, 0.81], "auc_se": [0.02] * 5},
            {"name": "grasp_energy threshold", "kind": "threshold", "metric": "grasp_energy",
             "sizes": [25, 100, 200, 300, 417], "auc_mean": [0.75, 0.77, 0.78, 0.79, 0.79], "auc_se": [0.02] * 5},
        ],
        "leave_one_group_out": [{"group": o, "auc": 0.7, "n": 50, "good": 30} for o in ("pitcher", "soda_can")],
    }


@pytest.fixture
def paper_summary() -> dict:
    """A fresh analysis summary holding the paper's own numbers (``paper_like()``)."""
    return paper_like()
