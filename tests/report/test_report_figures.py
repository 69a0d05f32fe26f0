"""Each figure function writes one readable PNG and rejects malformed input."""

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from grasplab.errors import ReportError
from grasplab.report import figures as F
from grasplab.report.style import DPI, model_colours, wrap_title


def assert_png(path: Path, min_w: int = 400, min_h: int = 300) -> tuple[int, int]:
    """The file is a PNG that PIL decodes fully, of a sensible size; its (width, height)."""
    assert path.is_file() and path.suffix == ".png"
    with Image.open(path) as im:
        assert im.format == "PNG"
        im.load()
        w, h = im.size
        extrema = im.convert("L").getextrema()
    assert min_w <= w <= 2500 and min_h <= h <= 2500, (w, h)
    assert extrema[0] < extrema[1], "image is blank"
    return w, h


def test_roc(tmp_path, holdouts):
    out = F.plot_roc(holdouts, tmp_path / "roc.png")
    assert out == tmp_path / "roc.png"
    assert_png(out)


def test_roc_custom_title_colours_and_mixed_repeats(tmp_path, holdouts, make_holdout):
    results = [*holdouts, make_holdout("short run", 2.0, 9, n_repeats=5)]
    out = F.plot_roc(results, tmp_path / "sub" / "roc", title="custom <title>", colours={"short run": "black"})
    assert out.name == "roc.png"  # suffix added, parent created
    assert_png(out)


def test_roc_empty_raises(tmp_path):
    with pytest.raises(ReportError, match="empty"):
        F.plot_roc([], tmp_path / "roc.png")


def test_learning_curves(tmp_path, curves):
    assert_png(F.plot_learning_curves(curves, tmp_path / "lc.png"))


def test_calibration(tmp_path, calibration):
    assert_png(F.plot_calibration(calibration, tmp_path / "cal.png", name="GP"))


def test_pca_curve(tmp_path, pca):
    w, h = assert_png(F.plot_pca_curve(pca, tmp_path / "pca.png"))
    assert w > h  # two panels side by side


def test_pc_surface_full(tmp_path, surface):
    out = F.plot_pc_surface(**{k: v for k, v in surface.items() if k != "path_xy"}, path=tmp_path / "s.png",
                            good_threshold=0.83, path_xy=surface["path_xy"])
    assert_png(out)


def test_pc_surface_minimal_and_nonuniform_grid(tmp_path, surface):
    s = dict(surface)
    s.pop("path_xy")
    s["grid_x"] = np.sort(np.r_[s["grid_x"][:-1], 4.5])  # not evenly spaced: drawn cell by cell
    assert_png(F.plot_pc_surface(**s, path=tmp_path / "s.png"))


def test_pc_surface_threshold_outside_range_is_noted_not_drawn(tmp_path, surface):
    s = dict(surface)
    s.pop("path_xy")
    s["prob"] = np.clip(s["prob"], 0.0, 0.5)
    s["std"] = np.zeros_like(s["std"])  # no uncertainty at all: no veil
    assert_png(F.plot_pc_surface(**s, path=tmp_path / "s.png", good_threshold=0.9))


@pytest.mark.parametrize(
    "change, match",
    [
        ({"prob": np.zeros((3, 3))}, "prob"),
        ({"points": np.zeros((5, 3))}, "points"),
        ({"y": np.full(120, 2)}, "labels"),
        ({"good_threshold": 1.5}, "good_threshold"),
        ({"path_xy": np.zeros(4)}, "path_xy"),
    ],
)
def test_pc_surface_rejects_bad_input(tmp_path, surface, change, match):
    s = {**surface, **change}
    with pytest.raises(ReportError, match=match):
        F.plot_pc_surface(**s, path=tmp_path / "s.png")


def test_success_histogram(tmp_path):
    rates = np.random.default_rng(0).binomial(10, 0.75, size=300) / 10
    assert_png(F.plot_success_histogram(rates, tmp_path / "h.png", threshold=0.8))


@pytest.mark.parametrize("rates", [np.array([]), np.array([0.5, 1.2]), np.array([0.5, np.nan])])
def test_success_histogram_rejects_bad_rates(tmp_path, rates):
    with pytest.raises(ReportError, match="rates"):
        F.plot_success_histogram(rates, tmp_path / "h.png")


def test_group_auc_with_nan_group(tmp_path, group_result):
    assert_png(F.plot_group_auc(group_result, tmp_path / "g.png"))


def test_group_auc_many_groups(tmp_path):
    from grasplab.evaluate.results import GroupResult

    g = 15
    result = GroupResult("KNN", np.array([f"object_{i:02d}" for i in range(g)]), np.linspace(0.5, 0.9, g),
                         np.full(g, 30), np.full(g, 20))
    w, _ = assert_png(F.plot_group_auc(result, tmp_path / "g.png"))
    assert w > 7 * DPI  # wider for more groups


def test_metric_screen(tmp_path, screen):
    assert_png(F.plot_metric_screen(screen, tmp_path / "m.png"))


def test_unwritable_path_raises_report_error(tmp_path, curves):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(ReportError, match="cannot write"):
        F.plot_learning_curves(curves, blocker / "lc.png")


def test_model_colours_follow_mapping_then_palette():
    cols = model_colours(["a", "b", "c"], {"b": "red"})
    assert cols[1] == "red" and cols[0] != cols[2]


def test_wrap_title_keeps_breaks_and_wraps_long_lines():
    out = wrap_title("short\n" + "word " * 40, 6.0)
    lines = out.split("\n")
    assert lines[0] == "short" and len(lines) >= 3 and all(len(line) <= 69 for line in lines)


def test_figures_leave_matplotlib_state_alone(tmp_path, curves):
    import matplotlib

    before = matplotlib.rcParams["font.size"], matplotlib.get_backend()
    F.plot_learning_curves(curves, tmp_path / "lc.png")
    assert (matplotlib.rcParams["font.size"], matplotlib.get_backend()) == before


def test_all_nan_curves_still_plot(tmp_path):
    from grasplab.evaluate.results import LearningCurve, PcaCurve

    nan = np.full(3, np.nan)
    curve = LearningCurve("untrained", np.array([5, 10, 20]), nan, nan, 3)
    assert_png(F.plot_learning_curves([curve], tmp_path / "lc.png"))
    pca = PcaCurve(np.array([0.6, 0.4]), np.array([1, 2]), np.full(2, np.nan), np.full(2, np.nan))
    assert_png(F.plot_pca_curve(pca, tmp_path / "pca.png"))


# ----------------------------------------------------------------------------- paper vs run


def test_paired_bars_with_missing_values_and_errors(tmp_path):
    out = F.plot_paired_bars(["pitcher", "soda can", "cd case"], {"paper": [56, 55, np.nan], "simulation": [12, 12, 12]},
                             tmp_path / "bars.png", "grasps", "Grasps per object", errors={"simulation": [1, 1, 2]})
    assert_png(out)


@pytest.mark.parametrize("kw, match", [
    (dict(labels=[], series={"a": []}), "nothing to plot"),
    (dict(labels=["x"], series={}), "no series"),
    (dict(labels=["x", "y"], series={"a": [1.0]}), "expected shape"),
    (dict(labels=["x"], series={"a": [1.0]}, errors={"b": [0.1]}), "no series named"),
])
def test_paired_bars_rejects_bad_input(tmp_path, kw, match):
    with pytest.raises(ReportError, match=match):
        F.plot_paired_bars(path=tmp_path / "b.png", xlabel="x", title="t", **kw)


def test_xy_series_paper_beside_run(tmp_path):
    out = F.plot_xy_series({"paper": ([0.05, 0.1, 0.15], [0.38, 0.5, 0.58], None),
                            "simulation": ([0.05, 0.1, 0.15], [0.7, 0.8, 0.85], [0.01, 0.01, 0.02])},
                           tmp_path / "xy.png", "FPR", "TPR", "operating points", dashed=["paper"],
                           marks={"paper crossover": 0.1}, ylim=(0, 1))
    assert_png(out)


@pytest.mark.parametrize("kw, match", [
    (dict(series={}), "no series"),
    (dict(series={"a": ([1, 2], [1], None)}), "expected shape"),
    (dict(series={"a": ([1, 2], [1, 2], None)}, dashed=["b"]), "no series named"),
    (dict(series={"a": ([1], [1])}), "expected"),
])
def test_xy_series_rejects_bad_input(tmp_path, kw, match):
    with pytest.raises(ReportError, match=match):
        F.plot_xy_series(path=tmp_path / "b.png", xlabel="x", ylabel="y", title="t", **kw)
