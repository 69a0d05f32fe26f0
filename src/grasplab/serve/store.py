"""The models a service scores with: named model files, reloaded atomically when they change.

Each model is a versioned JSON file written by ``grasplab fit`` (read by
:func:`grasplab.learn.model_io.load_model`; never pickle). A :class:`ModelStore` maps names to
:class:`ModelEntry` records. A request takes one entry and uses it throughout, and a reload
builds the new entry completely before it replaces the old one in a single assignment, so a
request sees the old model or the new one, never a mixture. A file that does not load (half
written, malformed, another format version) leaves the model that was serving in place; the
failure is kept on the entry and shown by ``GET /v1/models/{name}``.
"""

from __future__ import annotations

import hashlib
import json
import logging
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path

from grasplab.errors import GraspLabError, ServeError
from grasplab.learn.model_io import FittedModel, load_model

__all__ = ["ModelEntry", "ModelStore", "model_specs"]

log = logging.getLogger("grasplab.serve")


def model_specs(args: list[str] | tuple[str, ...]) -> dict[str, Path]:
    """Model names and files from command-line words ``PATH`` or ``NAME=PATH``.

    A bare path is named by its file stem (``model.json`` → ``model``).

    Raises:
        ServeError: an empty name, or two models of one name.
    """
    out: dict[str, Path] = {}
    for arg in args:
        name, sep, path = str(arg).partition("=")
        if not sep:
            name, path = Path(arg).stem, arg
        name = name.strip()
        if not name or not path:
            raise ServeError(f"model {arg!r}: expected PATH or NAME=PATH")
        if name in out:
            raise ServeError(f"two models named {name!r} ({out[name]} and {path}); name them with NAME=PATH")
        out[name] = Path(path)
    return out


def _signature(path: Path) -> tuple[int, int, int]:
    st = path.stat()
    return st.st_mtime_ns, st.st_size, st.st_ino


@dataclass(frozen=True)
class ModelEntry:
    """One served model, as loaded from its file.

    Attributes:
        name: the name requests use.
        path: the model file (never shown to clients; they see ``path.name``).
        model: the fitted pipeline with its decision threshold.
        version: ``sha256:`` and the first 16 hex digits of the file's SHA-256: equal versions
            score identically.
        loaded_at: [s since the epoch] when this version was loaded.
        signature: the file's (mtime [ns], size [bytes], inode) when it was read.
        reload_error: why the file's latest change did not load ("" when it did).
        format_version, grasplab_version: as written in the file.
    """

    name: str
    path: Path
    model: FittedModel
    version: str
    loaded_at: float
    signature: tuple[int, int, int]
    format_version: int
    grasplab_version: str
    reload_error: str = ""
    steps: tuple[str, ...] = field(default=())

    def describe(self) -> dict:
        """The model's public description (``GET /v1/models/{name}``)."""
        m = self.model
        return {
            "name": self.name, "version": self.version, "file": self.path.name,
            "features": list(m.feature_names), "decision_threshold": _finite_or_none(m.decision_threshold),
            "target_fpr": _finite_or_none(m.target_fpr), "label_threshold": _finite_or_none(m.label_threshold),
            "training": {"source": Path(m.training_source).name if m.training_source else "", "n_train": m.n_train},
            "steps": list(self.steps), "format_version": self.format_version,
            "grasplab_version": self.grasplab_version, "loaded_at": self.loaded_at,
            "reload_error": self.reload_error,
        }


def _finite_or_none(x: float) -> float | None:
    return float(x) if x == x and abs(x) != float("inf") else None


def _read_entry(name: str, path: Path) -> ModelEntry:
    """Load ``path`` once, checking that the file did not change while it was read.

    Raises:
        ModelFormatError: the file is not a loadable model.
        ServeError: the file changed while it was read (a writer is still at it) or vanished.
    """
    try:
        sig = _signature(path)
        before = path.read_bytes()
        model = load_model(path)
        after = path.read_bytes()
        if after != before or _signature(path) != sig:
            raise ServeError(f"model {name!r}: {path.name} changed while it was read")
    except OSError as exc:
        raise ServeError(f"model {name!r}: cannot read {path.name}: {exc.strerror or exc}") from exc
    head = json.loads(before)  # the header fields load_model does not keep
    steps = tuple(str(s.get("type", "?")) for s in head.get("steps", []) if isinstance(s, dict))
    return ModelEntry(name=name, path=path, model=model, version="sha256:" + hashlib.sha256(before).hexdigest()[:16],
                      loaded_at=time.time(), signature=sig, format_version=int(head.get("format_version", 0)),
                      grasplab_version=str(head.get("grasplab_version", "")), steps=steps)


class ModelStore:
    """Named models, each reloaded when its file changes.

    Args:
        files: model name → model file. Every file must load at start-up.

    Raises:
        ServeError: no models, or a file that cannot be read.
        ModelFormatError: a file that is not a grasplab model.
    """

    def __init__(self, files: Mapping[str, str | Path]):
        if not files:
            raise ServeError("no model files given: serve needs at least one model (grasplab fit ... --out model.json)")
        self._lock = threading.Lock()
        self._entries: dict[str, ModelEntry] = {name: _read_entry(name, Path(p)) for name, p in files.items()}
        self.default = next(iter(self._entries))
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    @property
    def names(self) -> tuple[str, ...]:
        """The served model names, in the order given."""
        return tuple(self._entries)

    def get(self, name: str | None) -> ModelEntry | None:
        """The entry named ``name`` (None: the first model given), or None if there is none."""
        return self._entries.get(self.default if name is None else name)

    def entries(self) -> tuple[ModelEntry, ...]:
        """Every entry, in the order given."""
        return tuple(self._entries.values())

    def refresh(self) -> list[str]:
        """Reload every model whose file changed since it was read.

        Returns:
            The names of the models replaced by a new version.
        """
        changed = []
        with self._lock:
            for name, entry in list(self._entries.items()):
                try:
                    sig = _signature(entry.path)
                except OSError as exc:
                    self._replace(name, entry, f"cannot read {entry.path.name}: {exc.strerror or exc}")
                    continue
                if sig == entry.signature:
                    continue
                try:
                    new = _read_entry(name, entry.path)
                except GraspLabError as exc:
                    self._replace(name, entry, str(exc), sig)
                    continue
                if new.version != entry.version:
                    changed.append(name)
                self._set(name, new)
        return changed

    def _replace(self, name: str, entry: ModelEntry, error: str, sig=None) -> None:
        """Keep ``entry`` serving, with the reason its file's change did not load."""
        if entry.reload_error != error or (sig is not None and sig != entry.signature):
            kept = replace(entry, reload_error=error, signature=entry.signature if sig is None else sig)
            self._set(name, kept)

    def _set(self, name: str, entry: ModelEntry) -> None:
        # one assignment of a new dict: readers hold the old mapping or the new one
        self._entries = {**self._entries, name: entry}

    def watch(self, interval: float) -> None:
        """Check the files every ``interval`` seconds in a daemon thread until :meth:`close`."""
        if self._thread is not None:
            return

        def loop():
            while not self._stop.wait(interval):
                try:
                    self.refresh()
                except Exception:  # keep watching: the models that serve stay as they are
                    log.exception("checking the model files failed")

        self._thread = threading.Thread(target=loop, name="grasplab-model-reload", daemon=True)
        self._thread.start()

    def close(self) -> None:
        """Stop watching the files."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)
            self._thread = None
