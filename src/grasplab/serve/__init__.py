"""grasplab.serve: the HTTP scoring service a robot's planner calls (``grasplab serve``).

* :mod:`~grasplab.serve.store` — :class:`ModelStore`: named model files, reloaded atomically.
* :mod:`~grasplab.serve.scoring` — request rows to the model's (m, d) inputs and scores.
* :mod:`~grasplab.serve.ranking` — :class:`~grasplab.serve.ranking.Ranker`: candidate poses on a
  registered object → autograsp, metrics, score (needs ``grasplab[sim]``; not imported here).
* :mod:`~grasplab.serve.app` — :func:`create_app`, the FastAPI routes; :mod:`~grasplab.serve.guard`,
  token, body limit and timing in front of them.
* :mod:`~grasplab.serve.server` — :func:`run`, uvicorn on a bound socket.

Needs ``grasplab[serve]`` (FastAPI, uvicorn, httpx). The client is :class:`grasplab.client.Client`;
docs/serve.md has the routes, limits and examples.
"""

from grasplab.serve.app import create_app
from grasplab.serve.scoring import InvalidRequest, feature_matrix, score_matrix
from grasplab.serve.server import bind, run
from grasplab.serve.settings import DEFAULT_HOST, DEFAULT_PORT, ServeSettings, is_loopback
from grasplab.serve.store import ModelEntry, ModelStore, model_specs

__all__ = [
    "DEFAULT_HOST", "DEFAULT_PORT", "InvalidRequest", "ModelEntry", "ModelStore", "ServeSettings", "bind",
    "create_app", "feature_matrix", "is_loopback", "model_specs", "run", "score_matrix",
]
