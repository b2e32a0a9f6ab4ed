"""Only the app's own page may drive the app: a guard in front of every request.

A local server is reachable from any web page the user visits.  Without this guard such a page
could POST a plan (a "simple" cross-site request, e.g. `Content-Type: text/plain`, needs no
preflight), and a DNS-rebinding page (its own name resolving to 127.0.0.1) could read results.
So: the `Host` header must name this server's own address and port (or `localhost` for a
loopback server), a request with an `Origin` must come from that same origin, a POST must carry
`application/json`, and the API refuses what a browser marks as sent by another site
(`Sec-Fetch-Site: cross-site` or `same-site`: an `<img>` or `<script>` of another page, which
sends no Origin).  Each refusal is a one-line JSON error.  Every reply carries the page's
Content-Security-Policy and `nosniff`, a second wall should data ever reach the page as markup.
"""
from __future__ import annotations

import ipaddress
import json


def _is_loopback(host: str) -> bool:
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return host == "localhost"


def allowed_hosts(server: tuple[str, int] | None, extra=()) -> set[str]:
    """The Host values that name a server listening at `server` (address, port)."""
    if server is None:
        return set(extra)
    host, port = server
    names = {host, f"[{host}]" if ":" in host and not host.startswith("[") else host}
    if _is_loopback(host):
        names |= {"localhost", "127.0.0.1", "[::1]"}
    out = {f"{n}:{port}" for n in names}
    if port in (80, None):
        out |= names
    return out | set(extra)


class SameOriginGuard:
    """ASGI middleware: refuse foreign Hosts, foreign Origins and non-JSON POSTs."""

    def __init__(self, app, extra_hosts=(), csp: str = ""):
        self.app, self.extra_hosts = app, tuple(extra_hosts)
        self.headers = [(b"x-content-type-options", b"nosniff"), (b"referrer-policy", b"no-referrer"),
                        (b"x-frame-options", b"DENY")]
        if csp:
            self.headers.append((b"content-security-policy", csp.encode()))

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        extra = self.headers

        async def send_with_headers(message):
            if message["type"] == "http.response.start":
                message = dict(message, headers=list(message.get("headers", [])) + extra)
            await send(message)
        return await self._guard(scope, receive, send_with_headers)

    async def _guard(self, scope, receive, send):
        headers = {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope.get("headers", [])}
        host = headers.get("host", "")
        why = None
        if host not in allowed_hosts(scope.get("server"), self.extra_hosts):
            why = f"unknown Host {host!r}: this server answers only to its own address"
        elif "origin" in headers and headers["origin"] != f"{scope.get('scheme', 'http')}://{host}":
            why = f"cross-origin request from {headers['origin']!r} refused"
        elif scope.get("path", "").startswith("/api/") and \
                headers.get("sec-fetch-site", "same-origin").lower() in ("cross-site", "same-site"):
            why = f"cross-site request refused (Sec-Fetch-Site: {headers['sec-fetch-site']})"
        elif scope["method"] == "POST" and \
                headers.get("content-type", "").split(";")[0].strip().lower() != "application/json":
            why = "a POST must be application/json"
        if why is None:
            return await self.app(scope, receive, send)
        status = 415 if why.startswith("a POST") else 403 if ("origin" in why or "cross-site" in why) else 421
        body = json.dumps({"error": why}).encode()
        await send({"type": "http.response.start", "status": status,
                    "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode())]})
        await send({"type": "http.response.body", "body": body})
