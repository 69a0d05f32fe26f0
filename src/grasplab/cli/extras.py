"""The optional extras' packages, and the message that says which extra to install.

A command that needs an extra and meets a ``ModuleNotFoundError`` for one of its packages
answers ``grasplab CMD needs grasplab[EXTRA]: pip install 'grasplab[EXTRA]' (no module named
'PKG')`` instead of a traceback. The package lists follow the extras of pyproject.toml (import
names: pillow is ``PIL``).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from grasplab.errors import GraspLabError

__all__ = ["EXTRA_PACKAGES", "install_command", "missing_package", "needs_extra", "requires_extra"]

#: The import names of each extra's packages.
EXTRA_PACKAGES = {
    "sim": ("mujoco", "trimesh", "networkx", "coacd", "PIL"),
    "serve": ("fastapi", "uvicorn", "httpx", "starlette", "pydantic", "anyio"),
}


def install_command(extra: str) -> str:
    """The pip command that installs ``extra``."""
    return f"pip install 'grasplab[{extra}]'"


def missing_package(exc: ModuleNotFoundError, extra: str) -> str | None:
    """The package of ``extra`` whose absence ``exc`` reports, or None if it is not one of them."""
    missing = (exc.name or "").partition(".")[0]
    return missing if missing in EXTRA_PACKAGES[extra] else None


def needs_extra(what: str, extra: str, missing: str) -> GraspLabError:
    """The error for ``what`` (e.g. "grasplab sample") when package ``missing`` of ``extra`` is absent."""
    return GraspLabError(f"{what} needs grasplab[{extra}]: {install_command(extra)} (no module named {missing!r})")


@contextmanager
def requires_extra(extra: str, what: str) -> Iterator[None]:
    """A block whose ModuleNotFoundError for a package of ``extra`` becomes :func:`needs_extra`'s error.

    Any other ModuleNotFoundError passes unchanged (a missing grasplab module is a bug, not an
    extra to install).
    """
    try:
        yield
    except ModuleNotFoundError as exc:
        missing = missing_package(exc, extra)
        if missing is None:
            raise
        raise needs_extra(what, extra, missing) from None
