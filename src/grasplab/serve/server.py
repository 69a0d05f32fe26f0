"""Running the service: uvicorn on a socket bound before it starts.

The socket is bound first so that the address, with the port the system chose for port 0,
is known (and printed by ``grasplab serve``) before the first request can arrive; uvicorn then
serves it in this process until SIGINT or SIGTERM.
"""

from __future__ import annotations

import socket
from collections.abc import Callable

import uvicorn

from grasplab.errors import ServeError
from grasplab.serve.app import create_app
from grasplab.serve.settings import ServeSettings
from grasplab.serve.store import ModelStore

__all__ = ["bind", "run"]


def bind(host: str, port: int) -> socket.socket:
    """A listening TCP socket on ``host``:``port`` (port 0: a free one).

    Raises:
        ServeError: the address cannot be bound (in use, not this machine's, ...).
    """
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    # IPPROTO_TCP named: asyncio turns Nagle off (TCP_NODELAY) only on sockets whose proto says
    # TCP, and with Nagle on every answer waits ~40 ms for the client's delayed ACK
    sock = socket.socket(family, socket.SOCK_STREAM, socket.IPPROTO_TCP)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind((host, port))
        sock.listen(2048)
    except OSError as exc:
        sock.close()
        raise ServeError(f"cannot listen on {host}:{port}: {exc.strerror or exc}") from exc
    sock.set_inheritable(True)
    return sock


def run(store: ModelStore, settings: ServeSettings, ranker=None,
        on_ready: Callable[[str], None] | None = None) -> None:
    """Serve ``store`` (and ``ranker``) until interrupted.

    Args:
        store: the models. settings: address, limits, token. ranker: objects for ``/v1/rank`` or None.
        on_ready: called with the base URL (``http://host:port``) once the socket listens.

    Raises:
        ServeError: the address cannot be bound.
    """
    sock = bind(settings.host, settings.port)
    host, port = sock.getsockname()[:2]
    url = f"http://[{host}]:{port}" if ":" in host else f"http://{host}:{port}"
    config = uvicorn.Config(create_app(store, settings, ranker), log_level="warning", access_log=False,
                            timeout_graceful_shutdown=5, lifespan="on", server_header=False)
    server = uvicorn.Server(config)
    if on_ready is not None:
        on_ready(url)
    try:
        server.run(sockets=[sock])
    finally:
        sock.close()
