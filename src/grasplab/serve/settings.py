"""What the scoring service is started with: address, limits, reloading, token.

The limits are part of the service's contract (docs/serve.md states them): a body over
``max_body_bytes`` is refused with 413 before it is parsed; more than ``max_rows`` rows or
``max_candidates`` candidates in one request is a 422 on that field.
"""

from __future__ import annotations

import ipaddress
from dataclasses import dataclass

from grasplab.errors import ServeError
from grasplab.util import check_count, check_real

__all__ = ["DEFAULT_HOST", "DEFAULT_PORT", "ServeSettings", "is_loopback"]

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8000


def is_loopback(host: str) -> bool:
    """Whether ``host`` names only this machine (127.0.0.0/8, ::1 or ``localhost``)."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


@dataclass(frozen=True)
class ServeSettings:
    """Settings of one service process.

    Attributes:
        host: address to bind; 127.0.0.1 (this machine only) unless set otherwise.
        port: TCP port; 0 picks a free one.
        max_body_bytes: [bytes] largest request body (default 8 MiB: 10,000 rows of twelve
            metrics written out in full is about 5 MiB).
        max_rows: most rows one ``/v1/score`` request may hold.
        max_candidates: most candidate grasps one ``/v1/rank`` request may hold.
        reload_interval: [s] how often the model files are checked for changes.
        workers: threads that score at once (each holds one BLAS thread; more than the cores
            only queues work inside the process instead of in front of it).
        token: the bearer token every ``/v1`` request must carry, or None for none.
    """

    host: str = DEFAULT_HOST
    port: int = DEFAULT_PORT
    max_body_bytes: int = 8 * 1024 * 1024
    max_rows: int = 10_000
    max_candidates: int = 1_000
    reload_interval: float = 1.0
    workers: int = 2
    token: str | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.host, str) or not self.host:
            raise ServeError(f"host must be an address such as {DEFAULT_HOST!r}, got {self.host!r}")
        port = check_count(self.port, "port", 0, error=ServeError)
        if port > 65535:
            raise ServeError(f"port must be in 0..65535, got {port}")
        check_count(self.max_body_bytes, "max_body_bytes", 1024, error=ServeError)
        check_count(self.max_rows, "max_rows", 1, error=ServeError)
        check_count(self.max_candidates, "max_candidates", 1, error=ServeError)
        check_real(self.reload_interval, "reload_interval", low=0.0, closed="neither", error=ServeError)
        check_count(self.workers, "workers", 1, error=ServeError)
        if self.token is not None and (not isinstance(self.token, str) or not self.token.strip()):
            raise ServeError("token must be a non-empty string (or None for no token)")
