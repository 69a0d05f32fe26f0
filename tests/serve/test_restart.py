"""A service with a bearer token, killed and restarted: same answers, same refusals."""

from __future__ import annotations

import httpx
import pytest

from grasplab.util.tables import read_frame


@pytest.fixture()
def token_server(serve_dir, tmp_path, server_process):
    token = tmp_path / "token"
    token.write_text("s3cret-token\n")
    proc = server_process(["model.json", "other.json", "--token-file", str(token), "--port", "0"], cwd=serve_dir)
    yield proc.start()
    proc.stop()


def _answers(url: str, rows: list[dict]) -> list:
    auth = {"Authorization": "Bearer s3cret-token"}
    with httpx.Client(base_url=url, headers=auth, timeout=60) as client:
        return [client.get("/v1/models").json(),
                client.post("/v1/score", json={"rows": rows}).json(),
                client.post("/v1/score", json={"model": "other", "rows": rows}).json(),
                client.post("/v1/score", json={"rows": rows[:1] + [{"x": 1.0}]}).json()]


@pytest.mark.slow  # two start-ups of the service (imports and model loading, ~10 s each on a loaded machine)
def test_token_is_required_and_answers_survive_a_kill(token_server, serve_dir):
    frame = read_frame(serve_dir / "rows.csv")
    names = [n for n in frame.columns if n in {"equilateralness", "grasp_volume", "finger_extension", "finger_spread",
                                               "finger_limit", "parallel_symmetry", "perpendicular_symmetry",
                                               "volume_enclosed", "skewness", "epsilon", "wrench_volume",
                                               "grasp_energy"}]
    rows = [{k: float(v) for k, v in r.items()} for r in frame[names].iloc[:200].to_dict("records")]
    url = token_server.url
    with httpx.Client(base_url=url) as anon:
        assert anon.post("/v1/score", json={"rows": rows}).status_code == 401
        assert anon.get("/v1/models", headers={"Authorization": "Bearer s3cret-tokeN"}).status_code == 401
        assert anon.get("/v1/models", headers={"Authorization": "Basic s3cret-token"}).status_code == 401
        resp = anon.get("/v1/models")
        assert resp.status_code == 401 and resp.headers["www-authenticate"] == "Bearer"
        assert anon.get("/healthz").status_code == 200  # liveness needs no token
    first = _answers(url, rows)
    assert first[1]["p_good"] != first[2]["p_good"] and "detail" in first[3]

    token_server.kill()
    with pytest.raises(httpx.TransportError):
        httpx.get(url + "/healthz", timeout=2)
    port = url.rsplit(":", 1)[1]
    token_server.args[token_server.args.index("0")] = port
    token_server.start()
    assert token_server.url == url
    again = _answers(url, rows)
    for a in (first[0], again[0]):
        for m in a:
            m.pop("loaded_at")
    assert again == first
