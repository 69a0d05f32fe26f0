"""The grasplab command end to end on a generated table, and its error handling."""

import pandas as pd
import pytest
from click.testing import CliRunner

from grasplab.cli import cli, main

COMMANDS = ["generate", "analyze", "fit", "predict", "demo", "objects", "simulate", "scene", "render", "metrics"]


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_has_help(command):
    res = CliRunner().invoke(cli, [command, "--help"])
    assert res.exit_code == 0 and "Usage" in res.output


def test_version():
    res = CliRunner().invoke(cli, ["--version"])
    assert res.exit_code == 0 and "0.1.0" in res.output


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    path = tmp_path_factory.mktemp("cli") / "table with space (1).csv"
    assert main(["generate", "--scale", "0.3", "--seed", "2", "--out", str(path)]) == 0
    return path


@pytest.mark.slow
def test_generate_analyze_fit_predict(table, tmp_path):
    assert main(["analyze", str(table), "--group", "object", "--repeats", "2", "--curve-repeats", "2",
                 "--workers", "1", "--out", str(tmp_path / "an")]) == 0
    assert (tmp_path / "an" / "report.html").exists()
    model = tmp_path / "model.json"
    assert main(["fit", str(table), "--repeats", "3", "--workers", "1", "--fpr", "0.1", "--out", str(model)]) == 0
    scored = tmp_path / "scored.parquet"
    assert main(["predict", str(model), str(table), "--out", str(scored)]) == 0
    df = pd.read_parquet(scored)
    assert {"p_good", "latent_mean", "latent_var", "good"} <= set(df.columns)
    assert df["p_good"].between(0, 1).all() and (df["latent_var"] >= 0).all()


def test_grasplab_errors_are_one_message_and_nonzero(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    assert main(["analyze", str(bad), "--out", str(tmp_path / "x")]) == 1
    err = capsys.readouterr().err
    assert "error:" in err and "bad.csv" in err and "Traceback" not in err


def test_debug_shows_the_traceback(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    from grasplab.errors import DataError

    with pytest.raises(DataError):
        main(["--debug", "analyze", str(bad), "--out", str(tmp_path / "x")])


def test_predict_names_missing_columns(table, tmp_path, capsys):
    model = tmp_path / "model.json"
    assert main(["fit", str(table), "--repeats", "2", "--workers", "1", "--out", str(model)]) == 0
    other = tmp_path / "other.csv"
    pd.read_csv(table).drop(columns=["grasp_energy"]).to_csv(other, index=False)
    assert main(["predict", str(model), str(other), "--out", str(tmp_path / "s.csv")]) == 1
    assert "grasp_energy" in capsys.readouterr().err


def test_usage_errors_exit_2(tmp_path):
    assert main(["analyze", str(tmp_path / "absent.csv"), "--out", str(tmp_path)]) == 2


def test_objects_lists_the_builtin_objects():
    res = CliRunner().invoke(cli, ["objects"])
    assert res.exit_code == 0 and "soda_can" in res.output


def test_metrics_command_adds_the_twelve_columns(tmp_path):
    import numpy as np

    from grasplab.geometry.transforms import quat_from_axis_angle
    from grasplab.hands import Grasp, write_grasps
    from grasplab.metrics import METRIC_NAMES

    side = quat_from_axis_angle([0, 1, 0], np.pi / 2)
    grasps = write_grasps([Grasp("power", "soda_can", [-0.053, 0.0, 0.06], side),
                           Grasp("far", "soda_can", [-0.3, 0.0, 0.06], side)], tmp_path / "grasps.csv")
    out = tmp_path / "with metrics.csv"
    assert main(["metrics", str(grasps), "--hand", "barrett", "--object", "soda_can", "--out", str(out)]) == 0
    df = pd.read_csv(out, keep_default_na=False, na_values=[""])
    assert set(METRIC_NAMES) <= set(df.columns)
    assert df.loc[df.grasp_id == "far", "metrics_reason"].item() == "no contacts"
    assert np.isfinite(df.loc[df.grasp_id == "power", list(METRIC_NAMES)].to_numpy(float)).all()


def test_unknown_object_lists_the_valid_names(capsys, tmp_path):
    assert main(["objects"]) == 0
    grasps = tmp_path / "g.csv"
    grasps.write_text("grasp_id,object,x,y,z,qw,qx,qy,qz,spread\n")
    assert main(["metrics", str(grasps), "--object", "teapot", "--out", str(tmp_path / "o.csv")]) == 1
    err = capsys.readouterr().err
    assert "teapot" in err and "soda_can" in err
