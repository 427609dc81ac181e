"""The client's real address: ``X-Forwarded-For`` and ``X-Forwarded-Proto`` count only from a trusted proxy.

uvicorn's own proxy-header handling is off (cli.py): with ``FORWARDED_ALLOW_IPS=*`` it took the
left-most ``X-Forwarded-For`` entry, which the client writes, so every login attempt could come from a
fresh address. Here the headers count only when the connection itself comes from one of
``WITS_TRUSTED_PROXIES`` (addresses, networks such as ``10.0.0.0/8``, or host names such as the compose
service ``proxy``, resolved again at most every :data:`RESOLVE_EVERY_S` when an unknown peer connects).
The client is then the right-most entry that is not a trusted proxy (each proxy appends what it saw;
the shipped nginx template sends only ``$remote_addr``). Without trusted proxies the headers are ignored.
"""
from __future__ import annotations

import asyncio
import ipaddress
import socket
import time

RESOLVE_EVERY_S = 5.0


class ClientAddress:
    """ASGI middleware setting ``scope["client"]`` and ``scope["scheme"]`` from a trusted proxy's headers.

    Example
    -------
    >>> trusted = ClientAddress(None, ["10.0.0.0/8", "127.0.0.1"])
    >>> trusted.client_in("203.0.113.7, 10.1.2.3")
    '203.0.113.7'
    >>> trusted.client_in("127.0.0.1")  # every entry a proxy: the first one
    '127.0.0.1'
    """

    def __init__(self, app, trusted: list[str] | tuple[str, ...]):
        self.app = app
        self.networks, self.names = [], []
        for entry in trusted:
            try:
                self.networks.append(ipaddress.ip_network(entry, strict=False))
            except ValueError:
                self.names.append(entry)
        self.resolved: set[str] = set()
        self.resolved_at = -RESOLVE_EVERY_S

    def trusts(self, host: str) -> bool:
        try:
            address = ipaddress.ip_address(host)
        except ValueError:
            return False
        if address.version == 6 and address.ipv4_mapped:
            address = address.ipv4_mapped
        return any(address in net for net in self.networks) or str(address) in self.resolved

    def client_in(self, forwarded_for: str) -> str:
        hosts = [h.strip() for h in forwarded_for.split(",") if h.strip()]
        for host in reversed(hosts):
            if not self.trusts(host):
                return host
        return hosts[0] if hosts else ""

    async def _resolve(self) -> None:
        self.resolved_at = time.monotonic()
        loop = asyncio.get_running_loop()
        found = set()
        for name in self.names:
            try:
                for *_, addr in await loop.getaddrinfo(name, None, type=socket.SOCK_STREAM):
                    found.add(addr[0])
            except OSError:
                pass
        self.resolved = found

    async def __call__(self, scope, receive, send):
        if scope["type"] in ("http", "websocket") and (self.networks or self.names):
            peer = (scope.get("client") or ("", 0))[0]
            if not self.trusts(peer) and self.names and time.monotonic() - self.resolved_at > RESOLVE_EVERY_S:
                await self._resolve()
            if self.trusts(peer):
                self._rewrite(scope)
        return await self.app(scope, receive, send)

    def _rewrite(self, scope) -> None:
        forwarded, proto = [], None
        for name, value in scope["headers"]:
            if name == b"x-forwarded-for":
                forwarded.append(value.decode("latin-1"))
            elif name == b"x-forwarded-proto":
                proto = value.decode("latin-1").strip().lower()
        if forwarded:
            host = self.client_in(", ".join(forwarded))
            if host:
                scope["client"] = (host, 0)
        if proto in ("http", "https"):
            scope["scheme"] = proto.replace("http", "ws") if scope["type"] == "websocket" else proto
