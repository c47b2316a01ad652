"""Access token for a server bound beyond loopback (pure ASGI middleware).

Every HTTP request and WebSocket must carry the token: as ``?token=...`` (the URL ``evakit
serve`` prints), an ``Authorization: Bearer ...`` header, or the ``evakit_token`` cookie that a
request with the right ``?token=`` sets (so the page's scripts and its WebSocket carry it).
"""

from __future__ import annotations

import hmac
import secrets
from http.cookies import SimpleCookie
from urllib.parse import parse_qs

COOKIE = "evakit_token"


def new_token() -> str:
    """A random URL-safe token (for ``evakit serve`` bound beyond loopback without one)."""
    return secrets.token_urlsafe(18)


class TokenMiddleware:
    """Refuses requests without the token (HTTP 401; WebSocket closed with code 4401)."""

    def __init__(self, app, token: str, allow=None) -> None:
        if not token:
            raise ValueError("TokenMiddleware needs a non-empty token")
        self.app = app
        self.token = token
        self.allow = allow
        """``allow(scope) -> bool``: requests let through without the token (participant
        session pages, which check their own participant key)."""

    def _given(self, scope) -> tuple[str | None, bool]:
        query = parse_qs(scope.get("query_string", b"").decode("latin-1"))
        if query.get("token"):
            return query["token"][0], True
        headers = {k.decode("latin-1").lower(): v.decode("latin-1")
                   for k, v in scope.get("headers", [])}
        auth = headers.get("authorization", "")
        if auth.lower().startswith("bearer "):
            return auth[7:].strip(), False
        if "cookie" in headers:
            cookie = SimpleCookie()
            try:
                cookie.load(headers["cookie"])
            except Exception:  # noqa: BLE001 - a malformed cookie header is no token
                return None, False
            if COOKIE in cookie:
                return cookie[COOKIE].value, False
        return None, False

    async def __call__(self, scope, receive, send) -> None:
        if scope["type"] not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        given, from_query = self._given(scope)
        ok = given is not None and hmac.compare_digest(given.encode(), self.token.encode())
        if not ok and self.allow is not None and self.allow(scope):
            await self.app(scope, receive, send)
            return
        if not ok:
            if scope["type"] == "websocket":
                await send({"type": "websocket.close", "code": 4401})
                return
            body = b"this evakit server needs its access token: open the URL it printed\n"
            await send({"type": "http.response.start", "status": 401, "headers": [
                (b"content-type", b"text/plain; charset=utf-8"),
                (b"content-length", str(len(body)).encode())]})
            await send({"type": "http.response.body", "body": body})
            return
        if scope["type"] == "http" and from_query:
            async def send_with_cookie(message):
                if message["type"] == "http.response.start":
                    cookie = f"{COOKIE}={self.token}; Path=/; HttpOnly; SameSite=Strict"
                    message = {**message, "headers": [*message.get("headers", []),
                                                      (b"set-cookie", cookie.encode())]}
                await send(message)
            await self.app(scope, receive, send_with_cookie)
            return
        await self.app(scope, receive, send)
