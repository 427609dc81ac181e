"""Security headers on every HTTP response (the web app, its files, the API), as an ASGI middleware.

The Content-Security-Policy lets the page run only scripts from this server (Vite emits the app as
module script files; three.js and uPlot need no eval), talk only to this server (fetch and the event
WebSocket), and never be framed. Styles may be inline: the app sets ``style`` attributes (the colour
swatches) and styles cannot run code. See docs/security.md.
"""
from __future__ import annotations

import base64
import hashlib
import re

_BASE = ("default-src 'self'", "script-src 'self'", "style-src 'self' 'unsafe-inline'",
         "img-src 'self' data: blob:", "font-src 'self'", "worker-src 'self' blob:", "object-src 'none'",
         "base-uri 'self'", "form-action 'self'", "frame-ancestors 'none'")
_HOST = re.compile(r"^[A-Za-z0-9.\-]+(:\d{1,5})?$|^\[[0-9A-Fa-f:.]+\](:\d{1,5})?$")

STATIC_HEADERS = {
    b"x-content-type-options": b"nosniff",
    b"referrer-policy": b"same-origin",
    b"x-frame-options": b"DENY",  # frame-ancestors for browsers that predate it
    b"cross-origin-opener-policy": b"same-origin",
    b"permissions-policy": b"camera=(), microphone=(), geolocation=()",
}


def content_security_policy(host: str | None) -> str:
    """The app's policy; ``connect-src`` names this host's ws:/wss: too (older Safari's 'self' lacks them).

    Examples
    --------
    >>> policy = content_security_policy("127.0.0.1:8000")
    >>> "script-src 'self';" in policy, "connect-src 'self' ws://127.0.0.1:8000 wss://127.0.0.1:8000" in policy
    (True, True)
    >>> "ws://" in content_security_policy("evil; script-src *")  # a malformed Host names nothing
    False
    """
    connect = "connect-src 'self'"
    if host and _HOST.match(host):
        connect += f" ws://{host} wss://{host}"
    return "; ".join((*_BASE, connect))


def docs_page_policy(html: bytes, cdn: str = "https://cdn.jsdelivr.net") -> str:
    """The policy of the Swagger UI page: its scripts and styles from ``cdn``, and its one inline
    script allowed by hash (not by 'unsafe-inline')."""
    hashes = " ".join(f"'sha256-{base64.b64encode(hashlib.sha256(s).digest()).decode()}'"
                      for s in re.findall(rb"<script>(.*?)</script>", html, re.S))
    return "; ".join(("default-src 'self'", f"script-src 'self' {cdn} {hashes}",
                      f"style-src 'self' {cdn} 'unsafe-inline'", "img-src 'self' data: https:",
                      "connect-src 'self'", "object-src 'none'", "base-uri 'self'", "frame-ancestors 'none'"))


class SecurityHeaders:
    """Add the headers to every HTTP response that does not set them itself."""

    def __init__(self, app):
        self.app = app

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        host = dict(scope.get("headers") or []).get(b"host", b"").decode("latin-1")

        async def with_headers(message):
            if message["type"] == "http.response.start":
                present = {name.lower() for name, _ in message.get("headers", [])}
                extra = [(k, v) for k, v in STATIC_HEADERS.items() if k not in present]
                if b"content-security-policy" not in present:
                    extra.append((b"content-security-policy", content_security_policy(host).encode()))
                message = {**message, "headers": [*message.get("headers", []), *extra]}
            await send(message)

        await self.app(scope, receive, with_headers)
