"""In-process parts of the service: model files and their reloading, settings, request rows, the command."""

from __future__ import annotations

import os
import socket
import subprocess
import sys

import numpy as np
import pytest

from grasplab.cli import main
from grasplab.errors import ModelFormatError, ServeError
from grasplab.learn.model_io import load_model
from grasplab.serve import InvalidRequest, ModelStore, ServeSettings, bind, feature_matrix, is_loopback, model_specs


def test_model_specs_names_by_stem_or_given_name(tmp_path):
    assert model_specs(["a/model.json", "b=x/other.json"]) == {"model": tmp_path.__class__("a/model.json"),
                                                                "b": tmp_path.__class__("x/other.json")}
    with pytest.raises(ServeError, match="two models named 'model'"):
        model_specs(["a/model.json", "b/model.json"])
    with pytest.raises(ServeError, match="NAME=PATH"):
        model_specs(["=x.json"])


def test_store_swaps_a_changed_file_whole_and_keeps_the_last_good_one(serve_dir, tmp_path):
    live = tmp_path / "live.json"
    live.write_bytes((serve_dir / "model.json").read_bytes())
    store = ModelStore({"live": live})
    first = store.get(None)
    assert store.get("live") is first and store.get("other") is None and store.refresh() == []
    tmp = tmp_path / ".tmp.json"
    tmp.write_bytes((serve_dir / "other.json").read_bytes())
    os.replace(tmp, live)
    assert store.refresh() == ["live"]
    second = store.get("live")
    assert second.version != first.version and first.model is not second.model  # the old entry is untouched
    X = np.ones((3, len(second.model.feature_names)))
    assert np.array_equal(second.model.predict(X)[0], load_model(serve_dir / "other.json").predict(X)[0])
    live.write_text("{")  # a writer that is not atomic, caught half-way
    assert store.refresh() == []
    kept = store.get("live")
    assert kept.model is second.model and kept.version == second.version and "not a JSON model" in kept.reload_error
    assert store.refresh() == [] and store.get("live") is kept  # the same failure is not retried
    live.write_bytes((serve_dir / "model.json").read_bytes())
    assert store.refresh() == ["live"] and store.get("live").version == first.version
    assert store.get("live").reload_error == ""


def test_store_refuses_what_is_not_a_model(tmp_path):
    with pytest.raises(ServeError, match="at least one model"):
        ModelStore({})
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "something-else"}')
    with pytest.raises(ModelFormatError, match="not a grasplab model"):
        ModelStore({"bad": bad})
    with pytest.raises(ServeError, match="cannot read"):
        ModelStore({"gone": tmp_path / "gone.json"})


def test_settings_checks():
    assert ServeSettings().host == "127.0.0.1"
    for kwargs in ({"port": 70000}, {"port": -1}, {"max_rows": 0}, {"workers": 0}, {"reload_interval": 0.0},
                   {"token": "  "}, {"max_body_bytes": 10}, {"host": ""}):
        with pytest.raises(ServeError):
            ServeSettings(**kwargs)
    assert is_loopback("127.0.0.1") and is_loopback("::1") and is_loopback("localhost") and is_loopback("127.8.0.1")
    assert not is_loopback("0.0.0.0") and not is_loopback("192.168.1.4") and not is_loopback("example.org")


def test_feature_matrix_is_in_model_order_and_names_bad_rows():
    X = feature_matrix([{"b": 2.0, "a": 1.0}, {"a": 3, "b": 4.0}], ("a", "b"), 10)
    assert X.dtype == np.float64 and X.tolist() == [[1.0, 2.0], [3.0, 4.0]]
    with pytest.raises(InvalidRequest) as err:
        feature_matrix([{"a": 1.0}, {"a": 1.0, "b": 2.0, "c": 3.0}], ("a", "b"), 10)
    assert [e["loc"] for e in err.value.errors] == [["body", "rows", 0, "b"], ["body", "rows", 1, "c"]]
    with pytest.raises(InvalidRequest, match="at most 1 rows"):
        feature_matrix([{"a": 1.0}, {"a": 1.0}], ("a",), 1)


@pytest.mark.slow
def test_the_command_says_what_to_install_without_the_serve_extra(serve_dir):
    code = ("import sys\n"
            "sys.modules['fastapi'] = None\n"
            "from grasplab.cli import main\n"
            f"sys.exit(main(['serve', {str(serve_dir / 'model.json')!r}]))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 1
    assert "grasplab serve needs grasplab[serve]: pip install 'grasplab[serve]'" in " ".join((out.stdout + out.stderr).split())


def test_the_command_refuses_bad_start_up_options_before_listening(serve_dir, capsys):
    model = str(serve_dir / "model.json")
    assert main(["serve", model, str(serve_dir / "sub" / "model.json")]) == 1
    assert "two models named 'model'" in capsys.readouterr().err
    assert main(["serve", str(serve_dir / "missing.json")]) == 1
    assert "cannot read missing.json" in " ".join(capsys.readouterr().err.split())
    pytest.importorskip("mujoco")
    assert main(["serve", model, "--object", "no_such_object"]) == 1
    assert "no_such_object" in capsys.readouterr().err


def test_the_listening_socket_is_tcp_so_that_answers_go_out_without_nagle_delay():
    sock = bind("127.0.0.1", 0)
    try:
        assert sock.proto == socket.IPPROTO_TCP and sock.getsockname()[0] == "127.0.0.1"
        with pytest.raises(ServeError, match="cannot listen"):
            bind("127.0.0.1", sock.getsockname()[1]).close()
    finally:
        sock.close()
