"""Latency and throughput of ``grasplab serve`` under load (targets: /v1/score of 1,000 rows with
50 concurrent clients, server-side p50 <= 5 ms and p99 <= 20 ms; /v1/rank of 100 poses <= 300 ms).

The service runs as its own process (``grasplab serve MODEL --object soda_can --port 0``) on
127.0.0.1, started the way a user starts it; an async httpx load generator in this process
keeps ``--clients`` requests in flight until ``--requests`` are answered or ``--seconds`` pass
(both bounded; only the loopback address is ever called). Each answer carries
``Server-Timing: app;dur=`` (request reaching the application to answer starting: parsing,
waiting for a worker, scoring, writing JSON) and ``model;dur=`` (the model's ``predict`` alone),
which give the server-side figures; the client-side latency adds the HTTP round trip and the
load generator's own time, which shares the two cores with the service.

The model is fitted here on grasplab's synthetic 522-grasp table (``grasplab generate`` and
``grasplab fit`` with 5 threshold splits; its size, 522 training rows, sets the cost of a
prediction), unless ``--model`` names one. The ratio column compares the server-side p50 with
``FittedModel.predict`` of the same rows called in this process, alone (the service's own
share), and the target.

    .venv/bin/python benchmarks/bench_serve.py                 # 50 clients x 1,000 rows, 600 requests
    .venv/bin/python benchmarks/bench_serve.py --quick         # small model, 8 clients, 60 requests
"""

from __future__ import annotations

import argparse
import asyncio
import json
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx
import numpy as np

from grasplab.analysis.fit import fit_model
from grasplab.data import PAPER_COUNTS, experience_from_frame, make_synthetic_experience
from grasplab.learn.model_io import load_model, save_model

from _timing import best_of, load, row  # benchmarks/ (the script's folder) is on sys.path

HOST = "127.0.0.1"


def fit_bench_model(path: Path, scale: float) -> Path:
    """The synthetic table at ``scale`` of the paper's counts, fitted with 5 threshold splits."""
    counts = {k: max(2, round(v * scale)) for k, v in PAPER_COUNTS.items()}
    table = experience_from_frame(make_synthetic_experience(counts, seed=0), source="synthetic.csv")
    return save_model(fit_model(table, repeats=5, seed=0).model, path)


def start_server(model: Path, workers: int, objects: bool) -> tuple[subprocess.Popen, str]:
    args = [sys.executable, "-m", "grasplab.cli", "serve", str(model), "--port", "0", "--host", HOST,
            "--workers", str(workers)] + (["--object", "soda_can"] if objects else [])
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + 180
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        found = re.search(r"on (http://\S+?) \(docs", line or "")
        if found:
            return proc, found.group(1)
        if not line and proc.poll() is not None:
            break
    proc.kill()
    raise SystemExit("grasplab serve did not start")


def _timings(resp: httpx.Response) -> dict[str, float]:
    return {m.group(1): float(m.group(2))
            for h in resp.headers.get_list("server-timing") for m in re.finditer(r"(\w+);dur=([\d.]+)", h)}


async def load_run(url: str, body: bytes, clients: int, requests: int, seconds: float) -> dict:
    """``clients`` concurrent posters of ``body`` until ``requests`` answers or ``seconds`` pass."""
    app, model, client_s, errors = [], [], [], 0
    left = requests
    limits = httpx.Limits(max_connections=clients, max_keepalive_connections=clients)
    headers = {"content-type": "application/json"}
    async with httpx.AsyncClient(base_url=url, timeout=120, limits=limits) as http:
        await http.post("/v1/score", content=body, headers=headers)  # warm
        start = time.perf_counter()
        stop_at = start + seconds

        async def one_client():
            nonlocal left, errors
            while left > 0 and time.perf_counter() < stop_at:
                left -= 1
                t = time.perf_counter()
                resp = await http.post("/v1/score", content=body, headers=headers)
                client_s.append(time.perf_counter() - t)
                if resp.status_code != 200:
                    errors += 1
                    continue
                tm = _timings(resp)
                app.append(tm["app"])
                model.append(tm["model"])

        await asyncio.gather(*(one_client() for _ in range(clients)))
        wall = time.perf_counter() - start
    return {"app_ms": np.array(app), "model_ms": np.array(model), "client_ms": 1000 * np.array(client_s),
            "wall_s": wall, "errors": errors}


def pct(a: np.ndarray, q: float) -> float:
    return float(np.percentile(a, q)) if a.size else float("nan")


def score_figures(url: str, all_rows: list[dict], model, args) -> list[str]:
    """The concurrent run, then one client alone with the same rows and with a single row."""
    out = []
    for n_rows, clients, requests in ((len(all_rows), args.clients, args.requests),
                                      (len(all_rows), 1, max(10, args.requests // 20)), (1, 1, 50)):
        rows = all_rows[:n_rows]
        body = json.dumps({"rows": rows}).encode()
        X = np.array([[r[n] for n in model.feature_names] for r in rows])
        alone = 1000 * best_of(lambda: model.predict(X), 5)  # noqa: B023 - called at once
        res = asyncio.run(load_run(url, body, clients, requests, args.seconds))
        n = res["app_ms"].size
        app, mdl, cli = res["app_ms"], res["model_ms"], res["client_ms"]
        print(f"{clients} clients x {len(rows)} rows: {n} answers in {res['wall_s']:.1f} s "
              f"({n / res['wall_s']:.1f} req/s, {n * len(rows) / res['wall_s']:,.0f} rows/s), {res['errors']} errors; "
              f"server-side p50 {pct(app, 50):.1f} ms, p99 {pct(app, 99):.1f}; model p50 {pct(mdl, 50):.1f}, "
              f"p99 {pct(mdl, 99):.1f}; client p50 {pct(cli, 50):.1f}, p99 {pct(cli, 99):.1f}; "
              f"predict alone in-process {alone:.1f} ms; {load()}", flush=True)
        value = (f"server-side p50 **{pct(app, 50):.1f} ms**, p99 {pct(app, 99):.1f} ms (model.predict p50 "
                 f"{pct(mdl, 50):.1f}, p99 {pct(mdl, 99):.1f}); client p50 {pct(cli, 50):.1f}, p99 {pct(cli, 99):.1f}; "
                 f"{n / res['wall_s']:.1f} req/s = {n * len(rows) / res['wall_s']:,.0f} rows/s; {n} requests, "
                 f"{res['errors']} errors")
        ratio = (f"x{pct(app, 50) / alone:.2f} of predict alone in-process ({alone:.1f} ms); "
                 f"target p50 5 ms: x{pct(app, 50) / 5:.1f}")
        out.append(row(f"/v1/score, {len(rows):,} row{'s' if len(rows) > 1 else ''}, {clients} "
                       f"client{'s' if clients > 1 else ''}", value, ratio, args.command))
    return out


def rank_figures(url: str, model, args) -> list[str]:
    from grasplab.geometry import builtin_object  # grasplab[sim]: only for the rank figure
    from grasplab.grasps import GraspScorer, sample_grasps
    from grasplab.hands import get_hand

    obj, hand = builtin_object("soda_can"), get_hand("barrett")
    grasps = sample_grasps(obj, hand, args.candidates, seed=0)
    cands = [{"id": g.id, "position": g.position.tolist(), "quaternion": g.quaternion.tolist(), "spread": g.spread}
             for g in grasps]
    body = json.dumps({"object": "soda_can", "candidates": cands}).encode()
    app, mdl = [], []
    with httpx.Client(base_url=url, timeout=120) as http:
        http.post("/v1/rank", content=body)  # warm
        for _ in range(args.rank_repeats):
            resp = http.post("/v1/rank", content=body)
            resp.raise_for_status()
            tm = _timings(resp)
            app.append(tm["app"])
            mdl.append(tm["model"])
        ranked = len(resp.json()["ranked"])
    scorer = GraspScorer(model, hand, obj)
    alone = 1000 * best_of(lambda: scorer(grasps), 3)
    app, mdl = np.array(app), np.array(mdl)
    print(f"rank {len(cands)} poses: server-side p50 {pct(app, 50):.0f} ms, max {app.max():.0f} "
          f"({ranked} scored); GraspScorer alone in-process {alone:.0f} ms; {load()}", flush=True)
    value = (f"server-side p50 **{pct(app, 50):.0f} ms**, max {app.max():.0f} ms over {app.size} calls "
             f"({ranked} of {len(cands)} scored)")
    ratio = f"x{pct(app, 50) / alone:.2f} of GraspScorer alone in-process ({alone:.0f} ms); target 300 ms: x{pct(app, 50) / 300:.1f}"
    return [row(f"/v1/rank, {len(cands)} poses on the soda can, 1 client", value, ratio, args.command)]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--model", type=Path, help="a model file (default: fit one on the synthetic table)")
    ap.add_argument("--rows", type=int, default=1000, help="rows per /v1/score request")
    ap.add_argument("--clients", type=int, default=50, help="concurrent clients")
    ap.add_argument("--requests", type=int, default=600, help="requests of the concurrent run (bounded)")
    ap.add_argument("--seconds", type=float, default=150.0, help="longest load run [s] (bounded)")
    ap.add_argument("--workers", type=int, default=2, help="the service's --workers")
    ap.add_argument("--candidates", type=int, default=100, help="poses per /v1/rank request")
    ap.add_argument("--rank-repeats", type=int, default=10)
    ap.add_argument("--no-rank", action="store_true", help="skip the /v1/rank figure (no grasplab[sim])")
    ap.add_argument("--quick", action="store_true", help="small model, 8 clients, 60 requests, 20 poses")
    args = ap.parse_args(argv)
    args.command = ".venv/bin/python benchmarks/bench_serve.py" + (" --quick" if args.quick else "")
    scale = 1.0
    if args.quick:
        scale, args.clients, args.requests, args.candidates, args.rank_repeats = 0.2, 8, 60, 20, 3
    with tempfile.TemporaryDirectory() as tmp:
        model_path = args.model or fit_bench_model(Path(tmp) / "model.json", scale)
        model = load_model(model_path)
        rng = np.random.default_rng(0)
        table = make_synthetic_experience({k: max(2, round(v * 2)) for k, v in PAPER_COUNTS.items()}, seed=1)
        picked = table.iloc[rng.integers(0, len(table), args.rows)]
        rows = [{n: float(v) for n, v in r.items()} for r in picked[list(model.feature_names)].to_dict("records")]
        print(f"model: {model.n_train} training rows, features {len(model.feature_names)}; {load()}", flush=True)
        proc, url = start_server(model_path, args.workers, not args.no_rank)
        try:
            lines = score_figures(url, rows, model, args)
            if not args.no_rank:
                lines += rank_figures(url, model, args)
        finally:
            proc.terminate()
            proc.wait(timeout=30)
    print("\nBENCHMARKS.md rows:")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
