"""A client of ``grasplab serve``: :class:`Client` (``grasplab[serve]``: httpx).

    from grasplab.client import Client

    with Client("http://127.0.0.1:8000") as client:
        scores = client.score([{"equilateralness": 0.79, ...}])   # rows keyed by feature name
        print(scores.p_good, scores.good)
        best = client.rank("soda_can", [{"id": "g1", "position": [0, 0, 0.1], "quaternion": [0, 1, 0, 0]}])

Answers other than 2xx raise :class:`~grasplab.errors.ServeError` with the status and the
server's reason (for a 422, the path of each offending field).
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import httpx
import numpy as np

from grasplab.errors import ServeError
from grasplab.util import frozen

__all__ = ["Client", "Ranking", "Scores"]


@dataclass(frozen=True)
class Scores:
    """A model's scores of m rows, in the order sent.

    Attributes:
        model: the model's name. version: its file's version (equal versions score identically).
        decision_threshold: P(good) at or above which a row is good (inf: never).
        p_good: (m,) float, P(good) in [0, 1]. latent_mean, latent_var: (m,) float, the GP's
            latent mean and variance (>= 0). good: (m,) bool, ``p_good >= decision_threshold``.
    """

    model: str
    version: str
    decision_threshold: float
    p_good: np.ndarray
    latent_mean: np.ndarray
    latent_var: np.ndarray
    good: np.ndarray


@dataclass(frozen=True)
class Ranking:
    """Candidates of one object scored by a model, best first.

    Attributes:
        model, version: the model. object, hand: what the candidates were closed on.
        ranked: dicts ``id, rank, p_good, latent_mean, latent_var, good`` by decreasing P(good).
        dropped: dicts ``id, reason`` of candidates that could not be scored.
        n_candidates: candidates sent.
    """

    model: str
    version: str
    object: str
    hand: str
    ranked: tuple[dict, ...]
    dropped: tuple[dict, ...]
    n_candidates: int

    @property
    def ids(self) -> tuple[str, ...]:
        """The ranked candidates' ids, best first."""
        return tuple(r["id"] for r in self.ranked)


def _rows(rows) -> list[dict]:
    """Rows as a list of ``{feature: float}``: from dicts, a pandas DataFrame or a column mapping."""
    if hasattr(rows, "to_dict") and hasattr(rows, "columns"):
        return [{str(k): float(v) for k, v in r.items()} for r in rows.to_dict("records")]
    if isinstance(rows, Mapping):
        names = list(rows)
        cols = [np.asarray(rows[n], dtype=float).ravel() for n in names]
        if len({c.size for c in cols}) > 1:
            raise ServeError(f"columns of unequal length: {dict(zip(names, (c.size for c in cols), strict=True))}")
        return [dict(zip(names, map(float, vals), strict=True)) for vals in zip(*cols, strict=True)]
    return [{str(k): float(v) for k, v in r.items()} for r in rows]


def _candidate(c) -> dict:
    """A candidate as the request's dict; a :class:`grasplab.hands.Grasp` (or anything with its
    fields) by its attributes, so that the client needs no simulator packages."""
    if not isinstance(c, Mapping) and hasattr(c, "position") and hasattr(c, "quaternion"):
        return {"id": str(c.id), "position": np.asarray(c.position, float).tolist(),
                "quaternion": np.asarray(c.quaternion, float).tolist(),
                "spread": float(getattr(c, "spread", 0.0)),
                "preshape": None if getattr(c, "preshape", None) is None else list(c.preshape)}
    return dict(c)


class Client:
    """Calls a ``grasplab serve`` service over HTTP.

    Args:
        url: the service's base URL, e.g. ``http://127.0.0.1:8000``.
        token: the bearer token, if the service was started with ``--token-file``.
        timeout: [s] per request.
    """

    def __init__(self, url: str, token: str | None = None, timeout: float = 30.0):
        headers = {"Authorization": f"Bearer {token}"} if token else {}
        self.url = url.rstrip("/")
        self._http = httpx.Client(base_url=self.url, headers=headers, timeout=timeout)

    def __enter__(self) -> Client:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        """Close the connection pool."""
        self._http.close()

    def _call(self, method: str, path: str, body: dict | None = None):
        try:
            # NaN and infinities go out as written (NaN, Infinity) for the service to refuse
            # with the field's path, so that a row is checked in one place
            content = None if body is None else json.dumps(body, allow_nan=True)
            resp = self._http.request(method, path, content=content,
                                      headers=None if body is None else {"Content-Type": "application/json"})
        except httpx.HTTPError as exc:
            raise ServeError(f"{method} {self.url}{path}: {exc}") from exc
        if resp.status_code >= 400:
            try:
                detail = resp.json().get("detail", resp.text)
            except ValueError:
                detail = resp.text
            if isinstance(detail, list):
                detail = "; ".join(f"{'.'.join(map(str, d.get('loc', ())))}: {d.get('msg', '')}" for d in detail)
            raise ServeError(f"{method} {path}: HTTP {resp.status_code}: {detail}")
        return resp.json()

    def health(self) -> dict:
        """``GET /healthz``: ``{"status": "ok", "models": n, "objects": k}``."""
        return self._call("GET", "/healthz")

    def models(self) -> list[dict]:
        """``GET /v1/models``: each served model's features, threshold, training summary and version."""
        return self._call("GET", "/v1/models")

    def model(self, name: str) -> dict:
        """``GET /v1/models/{name}``."""
        return self._call("GET", f"/v1/models/{name}")

    def objects(self) -> dict:
        """``GET /v1/objects``: the objects and hands ``rank`` accepts."""
        return self._call("GET", "/v1/objects")

    def score(self, rows, model: str | None = None) -> Scores:
        """Score rows of metric values.

        Args:
            rows: m rows: dicts of feature name → number, a pandas DataFrame of exactly the
                model's feature columns, or a mapping of feature name → (m,) values.
            model: a served model's name (None: the service's first).

        Returns:
            The :class:`Scores`, in row order.

        Raises:
            ServeError: the service answered an error (e.g. 422 naming a missing feature).
        """
        body = {"rows": _rows(rows)}
        if model is not None:
            body["model"] = model
        out = self._call("POST", "/v1/score", body)
        cut = out["decision_threshold"]
        return Scores(model=out["model"], version=out["version"],
                      decision_threshold=float("inf") if cut is None else float(cut),
                      p_good=frozen(np.asarray(out["p_good"], dtype=float)),
                      latent_mean=frozen(np.asarray(out["latent_mean"], dtype=float)),
                      latent_var=frozen(np.asarray(out["latent_var"], dtype=float)),
                      good=frozen(np.asarray(out["good"], dtype=bool)))

    def rank(self, object: str, candidates: Iterable, model: str | None = None,
             hand: str | None = None, top_k: int | None = None) -> Ranking:
        """Close, measure and score candidate grasps of a registered object.

        Args:
            object: an object the service registered (``grasplab serve --object NAME``).
            candidates: :class:`~grasplab.hands.Grasp` poses, or dicts with ``id``,
                ``position`` (3,) [m], ``quaternion`` (4,) w-x-y-z, optional ``spread`` [rad]
                and ``preshape``.
            model: a served model's name (None: the first). hand: a registered hand (None: the first).
            top_k: keep the best k.

        Returns:
            The :class:`Ranking`.

        Raises:
            ServeError: the service answered an error (404 unknown object, 422 bad pose, ...).
        """
        body: dict = {"object": object, "candidates": [_candidate(c) for c in candidates]}
        for key, value in (("model", model), ("hand", hand), ("top_k", top_k)):
            if value is not None:
                body[key] = value
        out = self._call("POST", "/v1/rank", body)
        return Ranking(model=out["model"], version=out["version"], object=out["object"], hand=out["hand"],
                       ranked=tuple(out["ranked"]), dropped=tuple(out["dropped"]), n_candidates=out["n_candidates"])
