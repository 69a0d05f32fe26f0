"""``grasplab objects --check``: the table, the findings and the verdicts on meshes with known faults."""

import numpy as np
import pytest
import trimesh

from grasplab.cli import main

FAST = ["--resolution", "24", "--samples", "1000"]


def _cup_file(path, scale=1000.0):
    """A closed cup (outer Ø80 mm, inner Ø70 mm, 100 mm tall) written in millimetres."""
    profile = np.array([[0, 0], [0.04, 0], [0.04, 0.1], [0.035, 0.1], [0.035, 0.005], [0, 0.005]])
    mesh = trimesh.creation.revolve(profile, sections=32)
    mesh.apply_scale(scale)
    mesh.export(path)
    return path


def _text(capsys):
    captured = capsys.readouterr()
    return " ".join(captured.out.split()), " ".join(captured.err.split())


def test_built_in_objects_pass(capsys):
    assert main(["objects", "--check", "--object", "cd_case", "--object", "soda_can", *FAST]) == 0
    out, _ = _text(capsys)
    assert "2 of 2 objects passed" in out
    assert "cd_case: fits the barrett hand: 10.4 mm at its thinnest" in out


def test_a_cup_hull_is_reported_full(tmp_path, capsys):
    cup = _cup_file(tmp_path / "cup.stl")
    assert main(["objects", "--check", "--object", str(cup), "--units", "mm", "--mass", "0.2",
                 "--decomposition", "hull", *FAST]) == 0
    out, _ = _text(capsys)
    assert "cup: the collision pieces fill" in out and "where the mesh is empty" in out
    assert "try --decomposition coacd" in out
    assert "0 of 1 objects passed; look at cup before simulating" in out


def test_wrong_units_make_the_object_too_large(tmp_path, capsys):
    cup = _cup_file(tmp_path / "cup.stl")
    assert main(["objects", "--check", "--object", str(cup), "--units", "m", "--mass", "0.2",
                 "--decomposition", "hull", *FAST]) == 0
    out, err = _text(capsys)
    assert "cup: too large for the barrett hand" in out and "wrong units?" in out
    assert "did you mean mm?" in err  # the loader's notice


def test_a_sheet_is_too_thin_for_the_parallel_jaw_steps(tmp_path, capsys):
    sheet = trimesh.creation.box((60.0, 60.0, 0.2))  # mm
    path = tmp_path / "sheet.stl"
    sheet.export(path)
    assert main(["objects", "--check", "--object", str(path), "--units", "mm", "--mass", "0.01",
                 "--decomposition", "hull", "--hand", "parallel_jaw", *FAST]) == 0
    out, _ = _text(capsys)
    assert "sheet: too thin for the parallel_jaw hand: 0.2 mm at its thinnest, under the 0.3 mm" in out


def test_object_is_for_check():
    assert main(["objects", "--object", "cd_case"]) == 2


@pytest.mark.parametrize("bad", [["--resolution", "2"], ["--samples", "10"]])
def test_bad_settings_are_named(bad, capsys):
    assert main(["objects", "--check", "--object", "cd_case", *bad]) == 1
    _, err = _text(capsys)
    assert "resolution must be >= 4 and samples >= 100" in err
