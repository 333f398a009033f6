"""The service's door: a shared key on every route but ``/health``, when one is set.

A key is compared in constant time (``hmac.compare_digest``), so a client cannot find it a byte at
a time from how long a refusal takes. It is read from ``X-API-Key`` or ``Authorization: Bearer``,
the two forms HTTP clients (Grasshopper's, Python's requests) set most easily. A refusal says which
is wrong: no key sent, a key sent (naming the header) that is not the service's, or keys sent that
differ (two headers, or one header twice: a proxy that adds one while the client sends another would
never learn which counted); it never echoes the key.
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
        if scope["type"] != "http" or scope["path"] in OPEN_PATHS:
            return await self.app(scope, receive, send)
        header, given = self._given(scope["headers"])
        if given is not None and hmac.compare_digest(given, self.key):
            return await self.app(scope, receive, send)
        # Which it is: a client that sent a key is not sent looking for a header. The key is never echoed.
        if given is not None:
            detail = (f"the key given as {header} is not this service's key (the one in its --api-key-file); "
                      "docs/http.md, 'The key'")
        elif header is not None:
            detail = (f"the key is given {header}, and they differ: send it once (X-API-Key: KEY or Authorization: "
                      "Bearer KEY), or the same key each time; docs/http.md, 'The key'")
        else:
            detail = ("this service needs its API key: send it as the header X-API-Key: KEY (or Authorization: "
                      "Bearer KEY); docs/http.md, 'The key'")
        body = json.dumps({"detail": detail}).encode()
        await send({"type": "http.response.start", "status": 401,
                    "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode()),
                                (b"www-authenticate", b'Bearer realm="adaptive-carving"')]})
        await send({"type": "http.response.body", "body": body})

    @staticmethod
    def _given(headers: list):
        """(the header it came in, the key sent); (None, None) where no header holds a key (an empty one is
        none); (where they came in, None) where keys sent in several headers, or one header given twice, differ."""
        given = []
        for name, value in headers:
            if name == b"x-api-key" and value.strip():
                given.append(("X-API-Key", value))
            scheme, _, token = value.partition(b" ") if name == b"authorization" else (b"", b"", b"")
            if scheme.lower() == b"bearer" and token.strip():
                given.append(("Authorization: Bearer", token.strip()))
        if len({key for _, key in given}) > 1:
            return " and ".join(dict.fromkeys(f"as {header}" for header, _ in given)) \
                + ("" if len({header for header, _ in given}) > 1 else " more than once"), None
        return given[0] if given else (None, None)
