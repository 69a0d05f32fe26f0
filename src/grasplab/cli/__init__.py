"""The ``grasplab`` command: parses arguments, calls the layers, prints results.

Errors of grasplab's own (``GraspLabError``) are shown as one line and exit with status 1;
``--debug`` shows the traceback instead. The commands live in modules by area:
:mod:`~grasplab.cli.tables` (experience tables; the core install), :mod:`~grasplab.cli.serve`
(``grasplab[serve]``, imported when it runs), :mod:`~grasplab.cli.simulation` and
:mod:`~grasplab.cli.reproduce` (``grasplab[sim]``). Where the simulator's packages are not
installed, the simulation commands are stand-ins that say what to install
(:mod:`~grasplab.cli.extras`), and the rest work.
"""

from __future__ import annotations

import importlib
import sys

import click

from grasplab import __version__
from grasplab.cli.display import console, print_error
from grasplab.cli.extras import install_command, missing_package, needs_extra
from grasplab.cli.serve import COMMANDS as SERVE_COMMANDS
from grasplab.cli.tables import COMMANDS as TABLE_COMMANDS
from grasplab.errors import GraspLabError

__all__ = ["SIM_COMMANDS", "cli", "main", "sim_commands"]

#: The command modules that need ``grasplab[sim]``, with the names of the commands each defines.
SIM_COMMANDS = {
    "grasplab.cli.simulation": ("objects", "sample", "metrics", "simulate", "scene", "render", "improve"),
    "grasplab.cli.reproduce": ("reproduce",),
}


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="grasplab")
@click.option("--debug", is_flag=True, help="Show tracebacks of errors.")
def cli(debug):
    """grasplab: learn which robot grasps will hold."""


def _needs_sim(name: str, missing: str) -> click.Command:
    """A stand-in for command ``name`` that says which extra to install (``missing``: the absent package)."""

    def fail(args):
        raise needs_extra(f"grasplab {name}", "sim", missing)

    return click.Command(name, callback=fail, params=[click.Argument(["args"], nargs=-1, type=click.UNPROCESSED)],
                         help=f"(needs grasplab[sim]: {install_command('sim')})", add_help_option=False,
                         context_settings={"ignore_unknown_options": True, "allow_extra_args": True})


def sim_commands(module: str, names: tuple[str, ...]) -> tuple[click.Command, ...]:
    """The commands of ``module``, or stand-ins named ``names`` where a ``grasplab[sim]`` package is missing."""
    try:
        return importlib.import_module(module).COMMANDS
    except ModuleNotFoundError as exc:
        missing = missing_package(exc, "sim")
        if missing is None:
            raise
        return tuple(_needs_sim(name, missing) for name in names)


for _command in (*TABLE_COMMANDS, *SERVE_COMMANDS):
    cli.add_command(_command)
for _module, _names in SIM_COMMANDS.items():
    for _command in sim_commands(_module, _names):
        cli.add_command(_command)


def main(argv=None) -> int:
    """Entry point: run the CLI, turning grasplab errors into one message and exit status 1."""
    args = sys.argv[1:] if argv is None else list(argv)
    try:
        rc = cli.main(args=args, prog_name="grasplab", standalone_mode=False)
    except click.exceptions.Abort:
        console.print("aborted")
        return 130
    except click.ClickException as exc:
        exc.show()
        return exc.exit_code
    except GraspLabError as exc:
        if "--debug" in args:
            raise
        print_error(str(exc))
        return 1
    return rc if isinstance(rc, int) else 0
