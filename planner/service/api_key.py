"""The service's door: a shared key on every route but ``/health``, when one is set.

A key is compared in constant time (``hmac.compare_digest``), so a client cannot find it a byte at
a time from how long a refusal takes. It is read from ``X-API-Key`` or ``Authorization: Bearer``,
the two forms HTTP clients (Grasshopper's, Python's requests) set most easily.
"""

import hmac
import json

OPEN_PATHS = ("/health",)
"""Answered without a key: a load balancer's or a script's is-it-up check."""


class ApiKey:
    """ASGI middleware: 401 for a request to any route but :data:`OPEN_PATHS` without ``key``."""

    def __init__(self, app, key: str):
        self.app, self.key = app, key.encode()

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http" or scope["path"] in OPEN_PATHS or self._holds_key(dict(scope["headers"])):
            return await self.app(scope, receive, send)
        body = json.dumps({"detail": "this service needs its API key: send it as the header X-API-Key: KEY (or "
                                     "Authorization: Bearer KEY); docs/http.md, 'The key'"}).encode()
        await send({"type": "http.response.start", "status": 401,
                    "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode()),
                                (b"www-authenticate", b'Bearer realm="adaptive-carving"')]})
        await send({"type": "http.response.body", "body": body})

    def _holds_key(self, headers: dict) -> bool:
        given = headers.get(b"x-api-key")
        if given is None:
            scheme, _, token = headers.get(b"authorization", b"").partition(b" ")
            given = token.strip() if scheme.lower() == b"bearer" else b""
        return hmac.compare_digest(given, self.key)
