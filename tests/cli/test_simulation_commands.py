"""The simulation commands end to end on a built-in object: sample, then one grasp's scene."""

import pandas as pd
import pytest

from grasplab.cli import main
from grasplab.hands import read_grasps


@pytest.fixture(scope="module")
def grasps(tmp_path_factory):
    path = tmp_path_factory.mktemp("sim") / "grasps.csv"
    assert main(["sample", "--object", "soda_can", "--hand", "barrett", "--n", "2", "--seed", "4",
                 "--out", str(path)]) == 0
    return path


def test_sample_writes_the_grasps_of_the_object(grasps):
    table = read_grasps(grasps)
    assert len(table) == 2 and {g.object for g in table} == {"soda_can"}


def test_scene_writes_one_grasps_model(grasps, tmp_path):
    grasp_id = str(pd.read_csv(grasps)["grasp_id"][0])
    out = tmp_path / "scene.xml"
    assert main(["scene", "--grasps", str(grasps), "--id", grasp_id, "--object", "soda_can", "--out", str(out)]) == 0
    assert out.read_text().lstrip().startswith("<mujoco")


def test_an_unknown_grasp_id_lists_the_ids(grasps, tmp_path, capsys):
    assert main(["scene", "--grasps", str(grasps), "--id", "nope", "--object", "soda_can",
                 "--out", str(tmp_path / "s.xml")]) == 1
    err = " ".join(capsys.readouterr().err.split())
    assert "no grasp with id 'nope'" in err and "soda_can-0" in err


def test_mesh_options_are_for_mesh_files_and_the_up_axis_is_a_choice(tmp_path):
    assert main(["sample", "--object", "soda_can", "--n", "1", "--mass", "0.2", "--out", str(tmp_path / "g.csv")]) == 0
    assert main(["sample", "--object", "soda_can", "--n", "1", "--up", "+q", "--out", str(tmp_path / "g.csv")]) == 2


def test_units_in_brackets_are_printed_as_written(capsys):
    assert main(["objects"]) == 0
    out = capsys.readouterr().out
    assert "size [mm]" in out and "mass [g]" in out
