"""A flood of bad requests: each is refused with a 4xx, and good requests keep their answers meanwhile."""

from __future__ import annotations

import asyncio
import json
import random
import time

import httpx

from grasplab.learn.model_io import load_model
from grasplab.util.tables import read_frame

N_BAD = 160
BAD_CLIENTS = 16


def _bad_bodies(row: dict) -> list[tuple[bytes, int]]:
    """(body, status) pairs of every kind of bad input."""
    name = next(iter(row))
    nan = dict(row, **{name: float("nan")})
    extra = dict(row, elbow=1.0)
    missing = {k: v for k, v in row.items() if k != name}
    return [
        (b'{"rows": [', 422), (b"\x00\xff garbage", 422), (b"[" * 50_000, 422), (b"", 422),
        (json.dumps({"rows": [nan]}).encode(), 422), (json.dumps({"rows": [extra]}).encode(), 422),
        (json.dumps({"rows": [missing]}).encode(), 422), (json.dumps({"rows": [{name: "x"}]}).encode(), 422),
        (json.dumps({"rows": "all of them"}).encode(), 422), (json.dumps({"model": "nope", "rows": [row]}).encode(), 404),
        (json.dumps({"rows": [row] * 10_001}).encode(), 422), (b" " * (8 * 1024 * 1024 + 1), 413),
    ]


async def _flood(url: str, rows: list[dict], want: list[float]) -> tuple[dict, list[float], int]:
    bad = _bad_bodies(rows[0])
    rng = random.Random(0)
    statuses: dict[int, int] = {}
    good_latency: list[float] = []
    good_ok = 0
    limits = httpx.Limits(max_connections=BAD_CLIENTS + 1)
    async with httpx.AsyncClient(base_url=url, timeout=60, limits=limits) as client:
        queue = [bad[rng.randrange(len(bad))] for _ in range(N_BAD)]
        done = asyncio.Event()

        async def attacker():
            while queue:
                body, status = queue.pop()
                resp = await client.post("/v1/score", content=body, headers={"content-type": "application/json"})
                assert resp.status_code == status, (resp.status_code, body[:60], resp.text[:200])
                statuses[resp.status_code] = statuses.get(resp.status_code, 0) + 1

        async def planner():
            nonlocal good_ok
            while not done.is_set():
                t = time.perf_counter()
                resp = await client.post("/v1/score", json={"rows": rows})
                good_latency.append(time.perf_counter() - t)
                assert resp.status_code == 200, resp.text
                assert resp.json()["p_good"] == want
                good_ok += 1

        good = asyncio.create_task(planner())
        await asyncio.gather(*(attacker() for _ in range(BAD_CLIENTS)))
        done.set()
        await good
    return statuses, good_latency, good_ok


def test_good_requests_are_answered_during_a_flood_of_bad_ones(server, serve_dir):
    model = load_model(serve_dir / "model.json")
    frame = read_frame(serve_dir / "rows.csv")[list(model.feature_names)].iloc[:100]
    rows = [{k: float(v) for k, v in r.items()} for r in frame.to_dict("records")]
    want = model.predict(frame.to_numpy(dtype=float))[0].tolist()
    statuses, latency, good_ok = asyncio.run(_flood(server.url, rows, want))
    assert sum(statuses.values()) == N_BAD and set(statuses) <= {404, 413, 422}
    assert good_ok >= 3, "the good client was starved"
    assert max(latency) < 30.0, f"a good request waited {max(latency):.1f} s"
    with httpx.Client(base_url=server.url) as client:
        assert client.get("/healthz").json()["status"] == "ok"
