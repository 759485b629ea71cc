"""The live viewer's web server: the standard library's threading HTTP server on loopback.

Routes: ``GET /`` the page, ``GET /live.js`` its script; ``POST /api/session`` opens a viewer's
session (its own tyre and stepper), ``POST /api/frame`` applies the page's commands, advances the
clock and returns the frame, ``POST /api/close`` ends a session (the page sends it when it goes),
``GET /api/status`` counts the sessions. A request is one short-lived thread; a session that no frame
has asked for in ``idle_s`` seconds is dropped, and at most ``max_sessions`` live at once, so viewers
coming and going leak neither threads nor memory.

The server answers its own page only (docs/live.md, "Who may talk to it"): every request must name
an allowed host in its ``Host`` header (the bound address, ``localhost``, ``127.0.0.1``, ``[::1]``
and the ``allow_hosts``), which defeats DNS rebinding; every POST must carry the server's token in
the ``X-Tyre-Ring-Token`` header (the page it serves holds it; a foreign page can neither read it
nor send a custom header without a preflight, which is refused) and, when it has an ``Origin``, the
server's own. Anything else is answered 403, with a line on stderr.
"""

from __future__ import annotations

import json
import secrets
import sys
import threading
import time
from collections.abc import Callable, Iterable
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from typing import Any

from ..errors import InvalidParameterError, TyreRingError
from ..model import Tyre
from ..simulate import IntegratorName
from .session import LiveSession

__all__ = ["LiveServer", "serve"]

#: The largest request body read, bytes (a frame's commands are a few hundred).
MAX_BODY = 64 * 1024
STATIC = {"/": ("page.html", "text/html; charset=utf-8"), "/live.js": ("live.js", "text/javascript")}
#: The header every POST carries the server's token in (the page reads it from its meta tag).
TOKEN_HEADER = "X-Tyre-Ring-Token"
#: The page's placeholder for the token, replaced when the page is served.
TOKEN_PLACEHOLDER = b"TYRE_RING_TOKEN"
#: The host names always allowed in a request's Host header, besides the bound address.
LOOPBACK_HOSTS = ("localhost", "127.0.0.1", "[::1]")


def host_name(value: str) -> str:
    """The host of a ``Host`` header or an address, lower case, without the port (``[::1]`` kept
    bracketed, a bare IPv6 address bracketed).

    Example:
        >>> host_name("LocalHost:8016"), host_name("[::1]:8016"), host_name("::1"), host_name("127.0.0.1")
        ('localhost', '[::1]', '[::1]', '127.0.0.1')
    """
    value = value.strip().lower()
    if value.startswith("["):
        return value[: value.find("]") + 1] if "]" in value else value
    if value.count(":") > 1:  # a bare IPv6 address
        return f"[{value}]"
    return value.split(":", 1)[0]


class LiveServer(ThreadingHTTPServer):
    """The server and its sessions. ``LiveServer(("127.0.0.1", 0), tyre)`` picks a free port.

    Example:
        >>> import tyre_ring as tr
        >>> server = LiveServer(("127.0.0.1", 0), tr.Tyre.preset("pirelli-175-70-r13"))
        >>> key, session = server.open_session()   # one per browser tab
        >>> server.url.startswith("http://127.0.0.1:"), server.session(key) is session
        (True, True)
        >>> server.server_close()
    """

    daemon_threads = True
    block_on_close = False

    def __init__(
        self,
        address: tuple[str, int],
        tyre: Tyre,
        *,
        integrator: IntegratorName = "symplectic_euler",
        dt: float | None = None,
        allow_unstable: bool = False,
        idle_s: float = 30.0,
        max_sessions: int = 32,
        allow_hosts: Iterable[str] = (),
    ) -> None:
        # check the tyre and step before listening: a bad tyre is a message, not a broken page
        self.make_session: Callable[[], LiveSession] = lambda: LiveSession(
            tyre, integrator=integrator, dt=dt, allow_unstable=allow_unstable
        )
        self.make_session()
        self.sessions: dict[str, LiveSession] = {}
        self.sessions_lock = threading.Lock()
        self.idle_s = idle_s
        self.max_sessions = max_sessions
        #: The secret every POST must carry (:data:`TOKEN_HEADER`); the served page holds it.
        self.token = secrets.token_urlsafe(24)
        self.page = {
            path: (
                resources.files(__package__)
                .joinpath("static", name)
                .read_bytes()
                .replace(TOKEN_PLACEHOLDER, self.token.encode()),
                kind,
            )
            for path, (name, kind) in STATIC.items()
        }
        super().__init__(address, LiveHandler)
        #: The host names a request's Host header may give (any port).
        self.allowed_hosts = frozenset(
            {host_name(str(self.server_address[0])), *LOOPBACK_HOSTS, *(host_name(h) for h in allow_hosts)}
        )

    @property
    def url(self) -> str:
        host, port = self.server_address[:2]
        return f"http://{host!s}:{port}/"

    def open_session(self) -> tuple[str, LiveSession]:
        with self.sessions_lock:
            self._expire()
            if len(self.sessions) >= self.max_sessions:
                raise InvalidParameterError(
                    f"too many viewers ({self.max_sessions}): close a tab or wait {self.idle_s:.0f} s"
                )
            key = secrets.token_hex(8)
            session = self.make_session()
            self.sessions[key] = session
            return key, session

    def session(self, key: object) -> LiveSession | None:
        with self.sessions_lock:
            self._expire()
            return self.sessions.get(key) if isinstance(key, str) else None

    def close_session(self, key: object) -> None:
        with self.sessions_lock:
            if isinstance(key, str):
                self.sessions.pop(key, None)

    def _expire(self) -> None:
        now = time.monotonic()
        for key in [k for k, s in self.sessions.items() if now - s.last_seen > self.idle_s]:
            del self.sessions[key]


class LiveHandler(BaseHTTPRequestHandler):
    server: LiveServer
    server_version = "tyre-ring-live"
    # one request a connection: no thread waits on an idle keep-alive socket
    protocol_version = "HTTP/1.0"
    timeout = 10

    def log_message(self, format: str, *args: Any) -> None:
        pass  # quiet: the terminal shows the URL and errors only

    def _send(self, status: HTTPStatus, body: bytes, kind: str) -> None:
        self.send_response(status)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(body)

    def _json(self, data: Any, status: HTTPStatus = HTTPStatus.OK) -> None:
        self._send(status, json.dumps(data, allow_nan=False).encode(), "application/json")

    def _error(self, status: HTTPStatus, message: str) -> None:
        self._json({"error": message}, status)

    def _refusal(self, post: bool) -> str | None:
        """Why this request is refused (None: it is not): a Host that is not this server's, and for
        a POST a foreign Origin or a missing or wrong token."""
        host = self.headers.get("Host")
        if host is None:
            return "no Host header"
        if host_name(host) not in self.server.allowed_hosts:
            allowed = ", ".join(sorted(self.server.allowed_hosts))
            return (
                f"Host {host!r} is not this server's (allowed: {allowed}; "
                "tyre-ring live --allow-host HOST adds one)"
            )
        if not post:
            return None
        origin = self.headers.get("Origin")
        if origin is not None and origin.strip().lower() != f"http://{host.strip().lower()}":
            return f"Origin {origin!r} is not this page's (http://{host})"
        if not secrets.compare_digest(self.headers.get(TOKEN_HEADER, ""), self.server.token):
            return f"no valid {TOKEN_HEADER} header (the page served at / sends it)"
        return None

    def _refused(self, post: bool) -> bool:
        """Answer 403 and say so on stderr if the request is refused."""
        reason = self._refusal(post)
        if reason is None:
            return False
        method = "POST" if post else "GET"
        print(f"tyre-ring live: refused {method} {self.path[:200]!r}: {reason}", file=sys.stderr, flush=True)
        self._error(HTTPStatus.FORBIDDEN, f"refused: {reason}")
        return True

    def do_GET(self) -> None:
        if self._refused(post=False):
            return
        path = self.path.split("?", 1)[0]
        if path in self.server.page:
            body, kind = self.server.page[path]
            self._send(HTTPStatus.OK, body, kind)
        elif path == "/api/status":
            with self.server.sessions_lock:
                self._json({"sessions": len(self.server.sessions), "threads": threading.active_count()})
        elif path == "/favicon.ico":
            self._send(HTTPStatus.NO_CONTENT, b"", "text/plain")
        else:
            self._error(HTTPStatus.NOT_FOUND, f"no page {path}")

    def _body(self) -> dict[str, Any]:
        try:
            length = int(self.headers.get("Content-Length") or 0)
        except ValueError:
            raise InvalidParameterError("bad Content-Length") from None
        if not 0 <= length <= MAX_BODY:
            raise InvalidParameterError(f"request body of {length} bytes is over {MAX_BODY}")
        raw = self.rfile.read(length) if length else b"{}"
        try:
            data = json.loads(raw)
        except (UnicodeDecodeError, json.JSONDecodeError):
            raise InvalidParameterError("the request body is not JSON") from None
        if not isinstance(data, dict):
            raise InvalidParameterError("the request body must be a JSON object")
        return data

    def do_POST(self) -> None:
        if self._refused(post=True):
            return
        try:
            data = self._body()
            if self.path == "/api/session":
                key, opened = self.server.open_session()
                self._json({"session": key, "info": opened.info(), **opened.frame()})
            elif self.path == "/api/frame":
                session = self.server.session(data.get("session"))
                if session is None:
                    self._error(HTTPStatus.NOT_FOUND, "no such session (the server restarted?)")
                    return
                session.apply(data.get("commands", []))
                session.advance(data.get("wall_s", 0.0))
                frame = session.frame()
                if data.get("version") != frame["version"]:
                    frame["info"] = session.info()
                self._json(frame)
            elif self.path == "/api/close":
                self.server.close_session(data.get("session"))
                self._json({"closed": True})
            else:
                self._error(HTTPStatus.NOT_FOUND, f"no action {self.path}")
        except TyreRingError as exc:
            self._error(HTTPStatus.BAD_REQUEST, " ".join(str(exc).split()))
        except (BrokenPipeError, ConnectionResetError):
            pass  # the page went away mid-answer
        except Exception as exc:  # a bug must cost one answer, never the server
            print(f"tyre-ring live: internal error on {self.path}: {exc!r}", file=sys.stderr)
            self._error(HTTPStatus.INTERNAL_SERVER_ERROR, f"internal error: {exc!r} (please report it)")


def serve(
    tyre: Tyre,
    *,
    host: str = "127.0.0.1",
    port: int = 8016,
    integrator: IntegratorName = "symplectic_euler",
    dt: float | None = None,
    allow_unstable: bool = False,
    open_browser: bool = False,
    ready: Callable[[LiveServer], object] | None = None,
    allow_hosts: Iterable[str] = (),
) -> None:
    """Serve the live viewer until Ctrl-C (it stops within a poll interval, 0.1 s).

    Binds ``host`` (loopback unless asked otherwise: then a warning, since anyone who can reach the
    address can drive the simulation). Requests must name this server's address, a loopback name or
    one of ``allow_hosts`` in their Host header (the page's own origin only: docs/live.md). Prints
    the URL; ``open_browser`` opens it; ``ready`` is called with the server once it listens.

    Example:
        >>> import threading, urllib.request, tyre_ring as tr
        >>> def fetch_then_stop(server):   # a viewer: asks for the page, then stops the server
        ...     print(b"<html" in urllib.request.urlopen(server.url, timeout=10).read().lower())
        ...     server.shutdown()
        >>> def check_and_stop(server):   # called once the server listens
        ...     threading.Thread(target=fetch_then_stop, args=(server,)).start()
        >>> serve(tr.Tyre.preset("pirelli-175-70-r13"), port=0, ready=check_and_stop)  # doctest: +ELLIPSIS
        tyre-ring live: http://127.0.0.1:...  (Ctrl-C stops)
        True
    """
    if host not in ("127.0.0.1", "localhost"):
        print(
            f"tyre-ring live: warning: serving on {host}, not 127.0.0.1: anyone who can reach that "
            "address can load the page and drive the simulation (there is no authentication)",
            file=sys.stderr,
        )
    server = LiveServer(
        (host, port),
        tyre,
        integrator=integrator,
        dt=dt,
        allow_unstable=allow_unstable,
        allow_hosts=allow_hosts,
    )
    try:
        # from here on Ctrl-C is a clean stop, even before the loop runs
        print(f"tyre-ring live: {server.url}  (Ctrl-C stops)", flush=True)
        if open_browser:
            import webbrowser

            threading.Thread(target=webbrowser.open, args=(server.url,), daemon=True).start()
        if ready is not None:
            ready(server)
        server.serve_forever(poll_interval=0.1)
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()
