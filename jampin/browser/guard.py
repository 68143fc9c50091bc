"""Only the page ``jampin view`` printed may talk to the view.

viser answers every HTTP request and websocket on its port; a web page the user
visits could connect to ``ws://127.0.0.1:PORT`` (or rebind its own host name to
127.0.0.1) and read the scene or press the controls. :class:`Guard` refuses,
with HTTP 403 before any websocket handshake, every request that

* names a host other than ``127.0.0.1:PORT`` or ``localhost:PORT`` (DNS rebinding),
* opens a websocket without an ``Origin`` header of one of those two addresses
  (a browser always sends it; another site's page sends its own), or
* does not start its path with the session's random token
  (the printed address is ``http://127.0.0.1:PORT/TOKEN/``).

viser has no hook for this: its server calls ``websockets.asyncio.server.serve``
with its own ``process_request`` (which serves the page) inside a closure.
:func:`start_guarded` therefore replaces that function for the few milliseconds
in which ``viser.ViserServer`` starts (the server binds its port before its
constructor returns), wrapping viser's ``process_request`` in the guard's; it
fails closed (:class:`ViewerUnavailableError`) if viser started its server some
other way.
"""

from __future__ import annotations

import dataclasses
import hmac
import http
import secrets
import threading
from collections.abc import Callable
from typing import Any, TypeVar

from jampin.exceptions import ViewerUnavailableError

#: Random bytes of the session token (URL-safe base64 in the address).
TOKEN_BYTES = 18
LOOPBACK_NAMES = ("127.0.0.1", "localhost")

_SERVE_LOCK = threading.Lock()
S = TypeVar("S")


@dataclasses.dataclass(frozen=True)
class Guard:
    """The session's token, and the checks every request to the view must pass.

    Attributes:
        token: the first path segment every request must have.
    """

    token: str = dataclasses.field(default_factory=lambda: secrets.token_urlsafe(TOKEN_BYTES))

    def refusal(self, port: int, path: str, headers: Any) -> str | None:
        """Why a request to ``path`` on ``port`` with ``headers`` is refused, or None.

        Args:
            port: the TCP port the request came in on.
            path: the request's path (with its query).
            headers: its headers (``websockets.datastructures.Headers``).
        """
        hosts = headers.get_all("Host")
        allowed = {f"{name}:{port}" for name in LOOPBACK_NAMES}
        if len(hosts) != 1 or hosts[0].strip().lower() not in allowed:
            return f"host {hosts!r} is not 127.0.0.1:{port} or localhost:{port}"
        if headers.get("Upgrade", "").lower() == "websocket":
            origins = headers.get_all("Origin")
            if len(origins) != 1 or origins[0].strip().lower() not in {f"http://{a}" for a in allowed}:
                return f"websocket from origin {origins!r}, not from the view's own page"
        if self.rest(path) is None:
            return "the path lacks the session's token: open the address jampin view printed"
        return None

    def rest(self, path: str) -> str | None:
        """``path`` without its leading ``/TOKEN`` (``"/"`` at least), or None without the token."""
        where, mark, query = path.partition("?")
        head, _, tail = where[1:].partition("/")
        if not where.startswith("/") or not hmac.compare_digest(head.encode(), self.token.encode()):
            return None
        return f"/{tail}{mark}{query}"

    def wrap(self, inner: Callable | None) -> Callable:
        """A websockets ``process_request`` that refuses what :meth:`refusal` names, redirects
        ``/TOKEN`` to ``/TOKEN/`` (so the page's relative addresses hold the token) and hands
        the rest to ``inner`` (viser's page server) with the token taken off the path."""

        def process_request(connection, request):
            port = connection.local_address[1]
            reason = self.refusal(port, request.path, request.headers)
            if reason is not None:
                return connection.respond(http.HTTPStatus.FORBIDDEN, f"jampin view: {reason}\n")
            upgrade = request.headers.get("Upgrade", "").lower() == "websocket"
            if not upgrade and request.path.partition("?")[0] == f"/{self.token}":
                response = connection.respond(http.HTTPStatus.FOUND, "")
                response.headers["Location"] = f"/{self.token}/"
                return response
            if inner is None:
                return None
            return inner(connection, dataclasses.replace(request, path=self.rest(request.path)))

        return process_request

    def url(self, host: str, port: int) -> str:
        """The page's address: ``http://HOST:PORT/TOKEN/``."""
        return f"http://{host}:{port}/{self.token}/"


def start_guarded(guard: Guard, start: Callable[[], S]) -> S:
    """``start()`` (which makes and starts a ``viser.ViserServer``), with ``guard`` in front
    of every websockets server started meanwhile; one call at a time in a process.

    Raises:
        ViewerUnavailableError: ``start()`` started no websockets server (a viser that
            serves some other way: its server is stopped, since it would be unguarded).
    """
    import websockets.asyncio.server as server_module

    original = server_module.serve
    started: list[bool] = []

    def serve(*args, process_request=None, **kwargs):
        started.append(True)
        return original(*args, process_request=guard.wrap(process_request), **kwargs)

    with _SERVE_LOCK:
        server_module.serve = serve
        try:
            server = start()
        finally:
            server_module.serve = original
    if not started:
        server.stop()
        raise ViewerUnavailableError(
            "a viser whose server starts through websockets.asyncio.server.serve "
            "(jampin guards that call against other web pages)"
        )
    return server
