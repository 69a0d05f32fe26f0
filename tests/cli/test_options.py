"""The shared option groups: the records they hand to commands, and choices from the registries."""

import subprocess
import sys

import click
import pytest
from click.testing import CliRunner

from grasplab.cli import cli, main
from grasplab.cli.options import experience_options, names, pipeline_options
from grasplab.data import ExperienceSpec
from grasplab.geometry import UNITS, UP_AXES
from grasplab.hands import HAND_NAMES
from grasplab.learn.gp import INFERENCES
from grasplab.learn.likelihoods import LIKELIHOODS
from grasplab.learn.pipeline import PipelineSpec
from grasplab.search import METHODS
from grasplab.sim import PROTOCOLS


def _records(*args):
    """What experience_options and pipeline_options hand a command for ``args``."""
    seen = {}

    @click.command()
    @experience_options
    @pipeline_options
    @click.option("--other", default=0, type=int)
    def probe(columns, spec, other):
        seen.update(columns=columns, spec=spec, other=other)

    res = CliRunner().invoke(probe, list(args))
    assert res.exit_code == 0, res.output
    return seen


def test_the_groups_hand_over_records_with_the_library_defaults():
    seen = _records()
    assert seen == {"columns": ExperienceSpec(), "spec": PipelineSpec(), "other": 0}


def test_the_groups_parse_every_option():
    seen = _records("--features", "grasp energy, volume (m3)", "--trials", "t1,t2", "--group", "object", "--id", "gid",
                    "--threshold", "0.7", "--drop-missing", "--select", "top", "--top-k", "2", "--components", "1",
                    "--inference", "ep", "--likelihood", "logit", "--alpha", "0.01", "--welch", "--other", "3")
    assert seen["columns"] == ExperienceSpec(features=("grasp energy", "volume (m3)"), trials=("t1", "t2"),
                                             group="object", id_column="gid", threshold=0.7, drop_missing=True)
    assert seen["spec"] == PipelineSpec(select="top", top_k=2, n_components=1, inference="ep", likelihood="logit",
                                        alpha=0.01, welch=True)
    assert seen["other"] == 3


def test_names_splits_on_commas_and_keeps_inner_spaces():
    assert names(" a b ,c(1),, ") == ("a b", "c(1)")
    assert names(None) is None


def test_options_keep_their_order_in_the_help():
    res = CliRunner().invoke(cli, ["fit", "--help"])
    listed = [line.split()[0] for line in res.output.splitlines() if line.startswith("  --")]
    order = ["--features", "--drop-missing", "--select", "--components", "--inference", "--welch", "--seed", "--fpr",
             "--out"]
    assert [o for o in listed if o in order] == order


def _command(name, group=cli):
    return group.get_command(click.Context(group), name)


def _choices(command, param, group=cli):
    option = next(p for p in _command(command, group).params if p.name == param)
    return tuple(option.type.choices)


def test_choices_come_from_the_registries():
    assert _choices("improve", "method") == tuple(METHODS)
    assert _choices("simulate", "protocol") == tuple(PROTOCOLS)
    for command in ("fit", "analyze"):
        assert _choices(command, "inference") == tuple(INFERENCES)
        assert _choices(command, "likelihood") == tuple(LIKELIHOODS)
    for command in ("sample", "metrics", "simulate", "scene", "render", "improve"):
        assert _choices(command, "units") == tuple(UNITS)
        assert _choices(command, "up") == tuple(UP_AXES)
        hand = next(p for p in _command(command).params if p.name == "hand")
        assert all(name in hand.help for name in HAND_NAMES)
    assert _choices("goins", "grasps_units", group=_command("reproduce")) == tuple(UNITS)


@pytest.mark.parametrize("command", ["sample", "improve", "simulate", "objects", "reproduce"])
def test_the_simulation_commands_have_help(command):
    res = CliRunner().invoke(cli, [command, "--help"])
    assert res.exit_code == 0 and "Usage" in res.output


def test_reproduce_goins_has_help():
    res = CliRunner().invoke(cli, ["reproduce", "goins", "--help"])
    assert res.exit_code == 0 and "--quick" in res.output


def test_conflicting_outcome_options_are_one_message(tmp_path, capsys):
    data = tmp_path / "t.csv"
    data.write_text("a,successes\n1,2\n")
    assert main(["analyze", str(data), "--successes", "successes", "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err
    assert "successes and n_trials go together" in " ".join(err.split())


def test_fpr_outside_the_open_unit_interval_is_a_usage_error(tmp_path):
    data = tmp_path / "t.csv"
    data.write_text("a,b\n1,2\n")
    assert main(["fit", str(data), "--fpr", "1", "--out", str(tmp_path / "m.json")]) == 2


def test_python_m_runs_the_command():
    res = subprocess.run([sys.executable, "-m", "grasplab.cli", "--version"], capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0 and "0.1.0" in res.stdout
