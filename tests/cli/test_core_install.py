"""The table commands without grasplab[sim]: MuJoCo and trimesh made unimportable in a subprocess.

``sys.modules[name] = None`` makes ``import name`` raise ModuleNotFoundError, as on a core-only
install; the commands then run in a fresh interpreter, so nothing imported by this test process
hides a missing package.
"""

import json
import subprocess
import sys
import textwrap

import pytest

import grasplab.cli.reproduce
import grasplab.cli.simulation
import click

from grasplab.cli import COMMANDS, cli
from grasplab.cli.extras import missing_package, requires_extra
from grasplab.errors import GraspLabError

#: The layers that need grasplab[sim]; a table command's module imports none of them.
SIM_LAYERS = ("grasplab.sim", "grasplab.grasps", "grasplab.geometry", "grasplab.hands", "grasplab.experiments",
              "grasplab.search", "grasplab.cli.simulation", "grasplab.cli.reproduce", "mujoco", "trimesh")

RUNNER = textwrap.dedent("""
    import contextlib, io, json, sys

    for name in ("mujoco", "trimesh"):
        sys.modules[name] = None
    from grasplab.cli import main

    results = []
    for argv in json.loads(sys.argv[1]):
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = main(argv)
        results.append({"rc": rc, "out": out.getvalue(), "err": " ".join(err.getvalue().split())})
    print(json.dumps(results))
""")


def core_only(commands, cwd) -> list[dict]:
    """Run each ``grasplab ARGS`` of ``commands`` in one interpreter where mujoco and trimesh cannot be
    imported: per command its exit status ``rc``, standard output ``out`` and standard error ``err``
    (whitespace runs made single spaces, so that wrapped lines read as one)."""
    argv = json.dumps([[str(a) for a in args] for args in commands])
    res = subprocess.run([sys.executable, "-c", RUNNER, argv], capture_output=True, text=True, cwd=cwd, timeout=900)
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout.splitlines()[-1])


def test_the_table_commands_module_imports_no_simulation_layer():
    # The package's __init__ tries the simulation modules too; stand an empty package in for it,
    # so that only what grasplab.cli.tables itself imports is loaded.
    code = textwrap.dedent(f"""
        import pathlib, sys, types
        import grasplab

        package = types.ModuleType("grasplab.cli")
        package.__path__ = [str(pathlib.Path(grasplab.__file__).parent / "cli")]
        sys.modules["grasplab.cli"] = package
        import grasplab.cli.tables

        print(",".join(sorted(m for m in sys.modules if m.startswith({SIM_LAYERS!r}))))
    """)
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == ""


STAND_INS = [
    ("sample", "--object", "soda_can", "--n", "2", "--out", "g.csv"),
    ("objects",),
    ("improve", "--help"),
    ("reproduce", "goins", "--quick", "--out", "run"),
]


@pytest.fixture(scope="module")
def core(tmp_path_factory):
    """The table commands and the stand-ins, run without mujoco and trimesh: (folder, results by name)."""
    folder = tmp_path_factory.mktemp("core")
    table, model = folder / "table.csv", folder / "model.json"
    commands = {
        "help": ("--help",),
        "generate": ("generate", "--scale", "0.3", "--seed", "1", "--out", table),
        "analyze": ("analyze", table, "--group", "object", "--repeats", "2", "--curve-repeats", "2", "--workers", "1",
                    "--out", folder / "analysis"),
        "fit": ("fit", table, "--repeats", "2", "--workers", "1", "--out", model),
        "predict": ("predict", model, table, "--out", folder / "scored.csv"),
        **{" ".join(args): args for args in STAND_INS},
    }
    return folder, dict(zip(commands, core_only(list(commands.values()), cwd=folder)))


@pytest.mark.slow
def test_help_answers_and_marks_the_simulation_commands(core):
    help = core[1]["help"]
    assert help["rc"] == 0, help["err"]
    for name in ("analyze", "fit", "predict", "generate", "demo", "sample", "simulate", "reproduce"):
        assert f"  {name} " in help["out"]
    assert "needs grasplab[sim]" in help["out"]


@pytest.mark.slow
@pytest.mark.parametrize("name", ["generate", "analyze", "fit", "predict"])
def test_the_table_commands_run_without_the_simulator(core, name):
    folder, results = core
    assert results[name]["rc"] == 0, results[name]["err"]
    assert "Traceback" not in results[name]["err"]
    written = {"generate": "table.csv", "analyze": "analysis/report.html", "fit": "model.json", "predict": "scored.csv"}
    assert (folder / written[name]).exists()


@pytest.mark.slow
@pytest.mark.parametrize("args", STAND_INS, ids=lambda args: args[0])
def test_simulation_commands_say_what_to_install(core, args):
    folder, results = core
    result = results[" ".join(args)]
    assert result["rc"] == 1
    assert f"grasplab {args[0]} needs grasplab[sim]: pip install 'grasplab[sim]'" in result["err"]
    assert "Traceback" not in result["err"]
    assert not (folder / "g.csv").exists() and not (folder / "run").exists()


def test_the_command_table_matches_the_modules_commands():
    modules = {"grasplab.cli.simulation": grasplab.cli.simulation, "grasplab.cli.reproduce": grasplab.cli.reproduce}
    ctx = click.Context(cli)
    for name, entry in COMMANDS.items():
        command = cli.get_command(ctx, name)
        assert command.name == name
        assert command.get_short_help_str(limit=80) == entry.summary, name
        if entry.module in modules:
            assert command in modules[entry.module].COMMANDS
    defined = {c.name for m in modules.values() for c in m.COMMANDS}
    assert defined <= set(COMMANDS)


def test_help_and_version_import_no_layer():
    code = ("import sys; from grasplab.cli import main; main(['--help']); "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('sklearn', 'mujoco', 'trimesh', 'pandas')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "[]"


def test_a_missing_module_that_is_not_a_sim_package_still_raises(monkeypatch):
    monkeypatch.setitem(sys.modules, "grasplab.cli.simulation", None)
    with pytest.raises(ModuleNotFoundError):
        cli.get_command(click.Context(cli), "sample")


def test_missing_package_names_only_an_extras_packages():
    assert missing_package(ModuleNotFoundError("x", name="mujoco._structs"), "sim") == "mujoco"
    assert missing_package(ModuleNotFoundError("x", name="PIL"), "sim") == "PIL"
    assert missing_package(ModuleNotFoundError("x", name="grasplab.sim"), "sim") is None
    assert missing_package(ModuleNotFoundError("x", name="fastapi"), "sim") is None
    assert missing_package(ModuleNotFoundError("x", name="fastapi"), "serve") == "fastapi"


def test_requires_extra_turns_only_the_extras_packages_into_the_message():
    with pytest.raises(GraspLabError, match=r"grasplab serve needs grasplab\[serve\]: pip install 'grasplab\[serve\]' "
                                            r"\(no module named 'uvicorn'\)"):
        with requires_extra("serve", "grasplab serve"):
            raise ModuleNotFoundError("no uvicorn", name="uvicorn")
    with pytest.raises(ModuleNotFoundError):
        with requires_extra("serve", "grasplab serve"):
            raise ModuleNotFoundError("no grasplab.nothing", name="grasplab.nothing")
