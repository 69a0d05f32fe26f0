"""Seeded random bodies for every route: whatever a client sends, the answer is never a 5xx."""

from __future__ import annotations

import json
import random

import pytest

from grasplab.learn.model_io import load_model

N_BODIES = 150

KEYS = ("model", "rows", "object", "hand", "top_k", "candidates", "id", "position", "quaternion", "spread",
        "preshape", "epsilon", "grasp_volume", "skewness", "x", "", "__proto__")
LEAVES = (0, 1, -1, 2**63, 1e100, -1e300, 1e-320, 0.5, True, False, None, "", "soda_can", "model", "barrett",
          "NaN", "../model.json", "\u0000", "é" * 3, [], {})


def _value(rng: random.Random, depth: int):
    kind = rng.random()
    if depth > 4 or kind < 0.45:
        return rng.choice(LEAVES)
    if kind < 0.7:
        return [_value(rng, depth + 1) for _ in range(rng.randrange(0, 5))]
    return {rng.choice(KEYS): _value(rng, depth + 1) for _ in range(rng.randrange(0, 6))}


def _body(rng: random.Random, good_row: dict, good_candidate: dict) -> bytes:
    """A random body, often one field away from a valid request."""
    base = rng.choice([{"rows": [dict(good_row)]}, {"object": "soda_can", "candidates": [dict(good_candidate)]}])
    target = base
    for _ in range(rng.randrange(1, 4)):  # walk into the request and break one thing
        if isinstance(target, dict) and target:
            key = rng.choice(list(target))
            if rng.random() < 0.5 and isinstance(target[key], (dict, list)) and target[key]:
                target = target[key]
                continue
            target[key if rng.random() < 0.7 else rng.choice(KEYS)] = _value(rng, 0)
        elif isinstance(target, list) and target:
            i = rng.randrange(len(target))
            if isinstance(target[i], (dict, list)) and rng.random() < 0.6:
                target = target[i]
                continue
            target[i] = _value(rng, 0)
        break
    text = json.dumps(base)
    if rng.random() < 0.1:  # cut it short, or splice in bytes
        text = text[: rng.randrange(len(text))]
    raw = text.encode()
    if rng.random() < 0.05:
        raw = raw.replace(b"1", b"\xff", 1)
    return raw


@pytest.mark.parametrize("route", ["/v1/score", "/v1/rank"])
def test_random_bodies_are_never_a_server_error(http, serve_dir, route):
    names = load_model(serve_dir / "model.json").feature_names
    row = {n: 0.5 for n in names}
    cand = {"id": "a", "position": [0.0, 0.0, 0.2], "quaternion": [0.0, 1.0, 0.0, 0.0], "spread": 0.0}
    rng = random.Random(route)
    seen = {}
    for _ in range(N_BODIES):
        body = _body(rng, row, cand)
        resp = http.post(route, content=body, headers={"content-type": "application/json"})
        assert resp.status_code < 500, (body[:300], resp.text[:300])
        seen[resp.status_code] = seen.get(resp.status_code, 0) + 1
    assert set(seen) <= {200, 404, 413, 422}, seen
    assert seen.get(422, 0) > N_BODIES // 3
