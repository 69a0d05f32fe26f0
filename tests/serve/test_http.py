"""The service over HTTP: routes, agreement with ``grasplab predict``, and every kind of bad input."""

from __future__ import annotations

import json
import os
import time

import numpy as np
import pandas as pd
import pytest

from grasplab.cli import main as cli_main
from grasplab.client import Client
from grasplab.errors import ServeError
from grasplab.learn.model_io import load_model
from grasplab.util.tables import read_frame


def _features(serve_dir) -> tuple[str, ...]:
    return load_model(serve_dir / "model.json").feature_names


def _rows(serve_dir, n=None) -> list[dict]:
    frame = read_frame(serve_dir / "rows.csv")
    names = list(_features(serve_dir))
    return [{k: float(v) for k, v in r.items()} for r in frame[names].iloc[:n].to_dict("records")]


def test_binds_loopback_by_default(server):
    assert server.url.startswith("http://127.0.0.1:")


def test_health_and_models(http, serve_dir):
    assert http.get("/healthz").json() == {"status": "ok", "models": 2, "objects": 1}
    listed = http.get("/v1/models").json()
    assert [m["name"] for m in listed] == ["model", "live"]
    info = http.get("/v1/models/model").json()
    model = load_model(serve_dir / "model.json")
    assert info["features"] == list(model.feature_names)
    assert info["decision_threshold"] == model.decision_threshold
    assert info["training"] == {"source": "model.csv", "n_train": model.n_train}
    assert info["version"].startswith("sha256:") and info["format_version"] == 1
    assert info["steps"][-1] == "gp_classifier"
    assert str(serve_dir) not in json.dumps(listed)  # file names only, never server paths
    assert http.get("/openapi.json").json()["paths"]["/v1/score"]["post"]


def test_score_agrees_with_predict_to_the_last_bit(http, serve_dir, tmp_path):
    scored = tmp_path / "scored.parquet"
    assert cli_main(["predict", str(serve_dir / "model.json"), str(serve_dir / "rows.csv"), "--out", str(scored)]) == 0
    want = pd.read_parquet(scored)
    with Client(str(http.base_url)) as client:
        got = client.score(read_frame(serve_dir / "rows.csv")[list(_features(serve_dir))], model="model")
    assert len(got.p_good) == len(want)
    for name in ("p_good", "latent_mean", "latent_var", "good"):
        assert np.array_equal(getattr(got, name), want[name].to_numpy()), name


def test_score_keeps_request_order(http, serve_dir):
    rows = _rows(serve_dir, 20)
    resp = http.post("/v1/score", json={"rows": rows})
    timing = " ".join(resp.headers.get_list("server-timing"))
    assert "app;dur=" in timing and "model;dur=" in timing  # what bench_serve.py reads
    forward = resp.json()
    backward = http.post("/v1/score", json={"rows": rows[::-1]}).json()
    assert backward["p_good"] == forward["p_good"][::-1]
    assert forward["good"] == [p >= forward["decision_threshold"] for p in forward["p_good"]]


def _error(resp, status):
    assert resp.status_code == status, resp.text
    return resp.json()["detail"]


@pytest.mark.parametrize(("body", "loc"), [
    ({"rows": [{"x": float("nan")}]}, ["body", "rows", 0, "x"]),
    ({"rows": [{"x": float("inf")}]}, ["body", "rows", 0, "x"]),
    ({"rows": [{"x": "0.5"}]}, ["body", "rows", 0, "x"]),
    ({"rows": [{"x": True}]}, ["body", "rows", 0, "x"]),
    ({"rows": [{"x": 1e101}]}, ["body", "rows", 0, "x"]),
    ({"rows": [{"x": -1e300}]}, ["body", "rows", 0, "x"]),
    ({"rows": [[1, 2]]}, ["body", "rows", 0]),
    ({"rows": []}, ["body", "rows"]),
    ({}, ["body", "rows"]),
    ({"rows": [{"x": 1}], "typo": 1}, ["body", "typo"]),
    ({"rows": [{"x": 1}], "model": 3}, ["body", "model"]),
])
def test_wrong_types_are_422_with_the_field_path(http, body, loc):
    detail = _error(http.post("/v1/score", content=json.dumps(body)), 422)
    assert loc in [d["loc"] for d in detail]


def test_huge_values_within_the_bound_are_scored(http, serve_dir):
    row = _rows(serve_dir, 1)[0]
    big = [{k: (1e100 if i == j else v) for j, (k, v) in enumerate(row.items())} for i in range(len(row))]
    resp = http.post("/v1/score", json={"rows": big})
    assert resp.status_code == 200, resp.text
    assert all(0.0 <= p <= 1.0 for p in resp.json()["p_good"])


def test_missing_and_extra_features_name_row_and_feature(http, serve_dir):
    rows = _rows(serve_dir, 3)
    names = _features(serve_dir)
    del rows[1][names[0]]
    rows[2]["wrist_angle"] = 0.1
    detail = _error(http.post("/v1/score", json={"rows": rows}), 422)
    assert {tuple(d["loc"]) for d in detail} == {("body", "rows", 1, names[0]), ("body", "rows", 2, "wrist_angle")}


@pytest.mark.parametrize("raw", [b'{"rows": [', b"not json", b"\xff\xfe\x00", b"[" * 100_000 + b"]" * 100_000, b""])
def test_malformed_json_is_422(http, raw):
    detail = _error(http.post("/v1/score", content=raw, headers={"content-type": "application/json"}), 422)
    assert detail[0]["loc"][0] == "body"


def test_body_limit_is_413_at_the_documented_size(http, serve_dir):
    limit = 8 * 1024 * 1024  # docs/serve.md: --max-body-bytes, default 8 MiB
    body = json.dumps({"rows": _rows(serve_dir, 1)}).encode()
    padded = body[:-1] + b" " * (limit - len(body)) + b"}"
    assert len(padded) == limit
    assert http.post("/v1/score", content=padded).status_code == 200
    resp = http.post("/v1/score", content=padded + b" ")
    assert resp.status_code == 413 and str(limit) in resp.json()["detail"]

    def chunks():  # no Content-Length: the limit holds on the bytes received
        for _ in range(9):
            yield b" " * (1024 * 1024)

    assert http.post("/v1/score", content=chunks()).status_code == 413


def test_too_many_rows_is_422(http, serve_dir):
    row = _rows(serve_dir, 1)[0]
    detail = _error(http.post("/v1/score", json={"rows": [row] * 10_001}), 422)
    assert detail[0]["loc"] == ["body", "rows"] and "10000" in detail[0]["msg"]


def test_unknown_model_and_object_are_404(http, serve_dir):
    assert "served: ['model', 'live']" in _error(http.post("/v1/score", json={"model": "nope", "rows": _rows(serve_dir, 1)}), 404)
    assert _error(http.get("/v1/models/nope"), 404)
    cand = [{"id": "a", "position": [0, 0, 0.2], "quaternion": [0, 1, 0, 0]}]
    assert "registered: ['soda_can']" in _error(http.post("/v1/rank", json={"object": "nope", "candidates": cand}), 404)
    assert _error(http.post("/v1/rank", json={"object": "soda_can", "hand": "nope", "candidates": cand}), 404)
    assert http.get("/v1/nothing").status_code == 404


def test_a_request_never_names_a_file(http, serve_dir):
    path = str(serve_dir / "model.json")
    assert http.post("/v1/score", json={"model": path, "rows": _rows(serve_dir, 1)}).status_code == 404
    cand = [{"id": "a", "position": [0, 0, 0.2], "quaternion": [0, 1, 0, 0]}]
    assert http.post("/v1/rank", json={"object": "/etc/passwd", "candidates": cand}).status_code == 404
    assert http.post("/v1/rank", json={"object": "soda_can", "hand": str(serve_dir / "h.json"),
                                       "candidates": cand}).status_code == 404


def test_models_reload_atomically_when_the_file_changes(http, serve_dir, server):
    rows = _rows(serve_dir, 50)
    before = http.post("/v1/score", json={"model": "live", "rows": rows}).json()
    other = (serve_dir / "other.json").read_bytes()
    tmp = server.live.with_name(".next.json")
    tmp.write_bytes(other)
    os.replace(tmp, server.live)  # how a writer replaces a file atomically
    want = load_model(serve_dir / "other.json").predict(np.array([[r[n] for n in _features(serve_dir)] for r in rows]))[0]
    seen = set()
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline:  # every answer is wholly the old model or wholly the new one
        got = http.post("/v1/score", json={"model": "live", "rows": rows}).json()
        assert got["p_good"] in (before["p_good"], want.tolist())
        seen.add(got["version"])
        if got["p_good"] == want.tolist():
            break
        time.sleep(0.05)
    assert got["p_good"] == want.tolist() and got["version"] != before["version"]
    # a broken write leaves the last good model serving, and says why
    server.live.write_text('{"format": "grasplab-model", "format_')
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline and not http.get("/v1/models/live").json()["reload_error"]:
        time.sleep(0.1)
    assert "live" in http.get("/v1/models/live").json()["reload_error"]
    assert http.post("/v1/score", json={"model": "live", "rows": rows}).json()["p_good"] == want.tolist()


def test_client_errors_carry_status_and_path(server, serve_dir):
    with Client(server.url) as client:
        assert [m["name"] for m in client.models()] == ["model", "live"]
        rows = _rows(serve_dir, 2)
        rows[0]["epsilon"] = float("nan")
        with pytest.raises(ServeError, match=r"HTTP 422: body\.rows\.0\.epsilon"):
            client.score(rows)
        with pytest.raises(ServeError, match="HTTP 404"):
            client.model("nope")
    with Client("http://127.0.0.1:9", timeout=2) as closed, pytest.raises(ServeError):
        closed.health()
