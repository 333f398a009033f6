"""A per-client rate limit: a token bucket for each client address, 429 with ``Retry-After`` past it.

Two buckets per client: every request (but ``/health``) takes a token from one, and each
``POST /plans``, which starts a job, one from a second, smaller one. A bucket holds a burst and
refills at its rate per minute, so a client may poll steadily at its rate for ever, or send a
burst at once, but not flood the service, queue jobs for the whole workshop or guess keys fast
(the limit runs before the key check, so refused keys count too).

A client is its address as the ASGI server gives it (``scope["client"]``). Behind a reverse
proxy every request comes from the proxy's address, unless the server is told to trust the
proxy's ``X-Forwarded-For``: ``carve serve`` believes it only from ``--trust-proxy`` addresses
(uvicorn alone would believe it from 127.0.0.1, and a local caller could rotate it). Past ``MAX_CLIENTS`` buckets, those of clients quiet long enough to be
full again are forgotten (and, were more than half still busy, all but the latest half), so
memory stays bounded whoever calls; a forgotten client starts again with a full bucket.
"""

import json
import math
import threading
import time
from dataclasses import dataclass

from planner.errors import PlannerError
from planner.service.api_key import OPEN_PATHS

MAX_CLIENTS = 10_000
"""Clients whose buckets are kept before the full ones are forgotten."""


@dataclass(frozen=True)
class Rate:
    """``per_minute`` tokens a minute, at most ``burst`` held (both whole numbers >= 1)."""

    per_minute: int
    burst: int

    def __post_init__(self):
        for name in ("per_minute", "burst"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise PlannerError(f"rate limit {name} is {value!r}; it must be a whole number >= 1")

    @classmethod
    def per_minute_or_none(cls, per_minute: int):
        """A rate of ``per_minute`` with ten seconds' worth as its burst; None for 0 (no limit)."""
        return cls(per_minute, max(1, per_minute // 6)) if per_minute else None

    def text(self) -> str:
        return f"{self.per_minute} a minute (bursts of {self.burst})"


class Buckets:
    """One token bucket per client for ``rate``; ``take(client)`` is 0 when a token was taken, else
    the seconds until one will be there. Thread-safe; ``clock`` is for tests.

    Examples
    --------
    >>> now = [0.0]
    >>> buckets = Buckets(Rate(per_minute=60, burst=2), clock=lambda: now[0])
    >>> [buckets.take("a") for _ in range(3)], buckets.take("b")
    ([0.0, 0.0, 1.0], 0.0)
    >>> now[0] = 1.0
    >>> buckets.take("a")
    0.0
    """

    def __init__(self, rate: Rate, clock=time.monotonic):
        self.rate, self.clock = rate, clock
        self.per_second = rate.per_minute / 60.0
        self.held = {}   # client: (tokens, when counted)
        self.lock = threading.Lock()

    def take(self, client: str) -> float:
        with self.lock:
            now = self.clock()
            tokens, then = self.held.get(client, (float(self.rate.burst), now))
            tokens = min(float(self.rate.burst), tokens + (now - then) * self.per_second)
            if tokens >= 1.0:
                self._keep(client, tokens - 1.0, now)
                return 0.0
            self._keep(client, tokens, now)
            return (1.0 - tokens) / self.per_second

    def _keep(self, client: str, tokens: float, now: float):
        self.held[client] = (tokens, now)
        if len(self.held) > MAX_CLIENTS:
            refill_s = self.rate.burst / self.per_second
            self.held = {c: (t, w) for c, (t, w) in self.held.items() if now - w < refill_s}
            if len(self.held) > MAX_CLIENTS // 2:   # a crowd of busy clients: keep the latest half, bounded
                latest = sorted(self.held.items(), key=lambda item: item[1][1])[-(MAX_CLIENTS // 2):]
                self.held = dict(latest)


class RateLimit:
    """ASGI middleware: 429 for a client past ``requests`` (any route but :data:`OPEN_PATHS`) or past
    ``plans`` (``POST /plans``); either may be None, for no limit."""

    def __init__(self, app, requests: Rate | None, plans: Rate | None):
        self.app = app
        self.limits = [(Buckets(rate), lambda scope: True, "requests") for rate in (requests,) if rate] + \
                      [(Buckets(rate), _starts_a_job, "plans submitted") for rate in (plans,) if rate]

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http" or scope["path"] in OPEN_PATHS:
            return await self.app(scope, receive, send)
        client = (scope.get("client") or ("unknown",))[0]
        for buckets, applies, what in self.limits:
            if applies(scope) and (wait_s := buckets.take(client)) > 0.0:
                return await _refuse(send, client, what, buckets.rate, wait_s)
        return await self.app(scope, receive, send)


def _starts_a_job(scope) -> bool:
    return scope["method"] == "POST" and scope["path"].rstrip("/") == "/plans"


async def _refuse(send, client: str, what: str, rate: Rate, wait_s: float):
    retry_s = max(1, math.ceil(wait_s))
    body = json.dumps({"detail": f"too many {what} from {client}: this service takes at most {rate.text()} from one "
                                 f"client; retry after {retry_s} s (docs/http.md, 'Limits')"}).encode()
    await send({"type": "http.response.start", "status": 429,
                "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode()),
                            (b"retry-after", str(retry_s).encode())]})
    await send({"type": "http.response.body", "body": body})
