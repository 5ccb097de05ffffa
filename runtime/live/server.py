"""The live view's web server: the page, its scene, a JSON snapshot and a stream of frames.

Routes: `/` the page (and its script and style, shipped beside this file in `page/`); `/scene` what
the page draws once (the chart's SVG, goals, config); `/state` a JSON snapshot (trial time `t`,
the active states, the latest signals, the outcome); `/events` a server-sent-events stream of
frames, state changes and the outcome, for the page and for other tools; `/recording` every frame
of a recording at once (the view's player); `POST /stop` (robot trials only) stops the trial as
Ctrl-C does.

Why the standard library's `http.server` (ThreadingHTTPServer) and server-sent events: the page
needs a handful of GET routes and one one-way stream, which SSE is over plain HTTP (the browser's
EventSource reconnects by itself); every client gets a thread of its own that blocks only itself
(a stalled browser stalls its own send, then skips ahead, dropping frames), and nothing here runs
an event loop beside the 500 Hz loop or adds a dependency. starlette/uvicorn or websockets would
bring an asyncio loop thread and a package for three routes and one stream.

It listens on a loopback address unless asked otherwise (`allow_remote`).
"""

from __future__ import annotations

import _thread
import ipaddress
import json
import socket
import threading
import time
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from urllib.parse import urlsplit

from proactive_hri.config.errors import InputError

from .frames import Publisher
from .scene import scene_of_trial

STREAM_RATE = 20.0  # Hz: how often a stream sends what is new
SEND_TIMEOUT = 20.0  # s a send may block before the server gives up on that client
STREAM_BUFFER = 32 * 1024  # bytes a stream may have in flight: past that a page that stops reading drops frames, never queues seconds of them
PAGE_FILES = {"/": ("index.html", "text/html; charset=utf-8"), "/page.js": ("page.js", "text/javascript; charset=utf-8"),
              "/page.css": ("page.css", "text/css; charset=utf-8")}
STOP_HEADER = "X-Proactive-Stop"  # a plain form on another site cannot set it: only this page's button stops


class LiveError(ValueError, InputError):
    """A live view that cannot be served as asked (the message is one line)."""


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def parse_address(text: str, flag: str = "--live") -> tuple[str, int]:
    """`[HOST:]PORT` (an IPv6 host in brackets) as (host, port); the host defaults to 127.0.0.1."""
    host, sep, port = str(text).rpartition(":")
    if not sep:
        host, port = "127.0.0.1", text
    host = host.strip("[]") if host.startswith("[") else host
    if not port.isdigit() or not 0 <= int(port) <= 65535 or (sep and not host):
        raise LiveError(f"{flag}: expects [HOST:]PORT with a port from 0 to 65535, got {text!r}")
    return host, int(port)


def _page(name: str) -> bytes:
    return resources.files(__package__).joinpath("page", name).read_bytes()


class _Client:
    """What one stream has been sent (frames) and has missed (dropped): a slow page drops frames."""

    def __init__(self, address):
        self.address = address
        self.sent = 0
        self.dropped = 0
        self.open = True
        self.told_end = False  # the trial's outcome was sent


class LiveView:
    """A live page served on `host:port` (0: any free port; `url` says which).

    Started once; `attach(config)` for each trial gives the loop's observer (a Publisher), whose
    `finish(outcome)` tells the page how the trial ended; `show(scene, RecordingSource(...))` serves
    a recording instead. A robot trial's page has a Stop button: pressed, `stop_requested` is set and
    `on_stop` runs (default: the main thread gets a KeyboardInterrupt, as Ctrl-C gives it)."""

    def __init__(self, host: str = "127.0.0.1", port: int = 0, allow_remote: bool = False, on_stop=None,
                 flag: str = "--live"):
        if not allow_remote and not is_loopback(host):
            raise LiveError(f"{flag}: {host} is not a loopback address; the live view listens on 127.0.0.1 "
                            "unless --allow-remote is given")
        family = socket.AF_INET6 if ":" in host else socket.AF_INET
        server_class = type("_Server", (_Server,), {"address_family": family})
        try:
            self._server = server_class((host, port), _Handler)
        except OSError as exc:
            raise LiveError(f"{flag}: cannot listen on {host}:{port}: {exc.strerror or exc}") from None
        self._server.view = self
        self.host, self.port = host, self._server.server_address[1]
        self.scene: dict | None = None
        self.source = None  # a Publisher (live) or a RecordingSource
        self.generation = 0  # one more with every trial attached: a page reloads its scene
        self.stop_requested = threading.Event()
        self.on_stop = on_stop or (lambda: _thread.interrupt_main())
        self.clients: list[_Client] = []
        self.closing = False
        self._thread = threading.Thread(target=self._server.serve_forever, kwargs={"poll_interval": 0.2},
                                        name="live-view", daemon=True)
        self._thread.start()

    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}/"

    def attach(self, config, robot: bool = False, pace: float = 0.0) -> Publisher:
        """A new trial on the page: its scene from `config` (a TrialConfig), and its publisher (`pace`:
        simulated seconds per wall-clock second, 0 for none; a robot's trial runs on the robot's clock)."""
        scene = scene_of_trial(config, robot)
        publisher = Publisher(scene["control_rate"], 0.0 if robot else pace, scene["hlc_rate"])
        self.show(scene, publisher)
        return publisher

    def show(self, scene: dict, source) -> None:
        """Put `scene` and its `source` (a Publisher or a RecordingSource) on the page; open pages reload."""
        self.stop_requested.clear()
        self.scene, self.source = scene, source
        self.generation += 1

    def wait_for_pages(self, timeout: float) -> None:
        """Give every open stream up to `timeout` s to have been sent the outcome (then the server may close)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and any(c.open and not c.told_end for c in self.clients):
            time.sleep(0.05)

    def close(self) -> None:
        """Stop serving (every stream ends within a stream period). Idempotent."""
        if self.closing:
            return
        self.closing = True
        self._server.shutdown()
        self._server.server_close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class _Server(ThreadingHTTPServer):
    daemon_threads = True
    allow_reuse_address = True
    request_queue_size = 16


class _Handler(BaseHTTPRequestHandler):
    server_version = "proactive-live"
    timeout = SEND_TIMEOUT  # a client that stops reading blocks its own thread this long at most

    def log_message(self, format, *args):  # noqa: A002 - the base class's name
        pass  # the trial's console is the experimenter's: no line per request

    @property
    def view(self) -> LiveView:
        return self.server.view

    def _send(self, body: bytes, kind: str, status=HTTPStatus.OK) -> None:
        self.send_response(status)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(body)

    def _json(self, value, status=HTTPStatus.OK) -> None:
        self._send(json.dumps(value, allow_nan=False).encode(), "application/json", status)

    def do_GET(self):  # noqa: N802 - the base class's name
        url = urlsplit(self.path)
        view = self.view
        try:
            if url.path in PAGE_FILES:
                name, kind = PAGE_FILES[url.path]
                self._send(_page(name), kind)
            elif url.path == "/scene":
                self._json(view.scene)
            elif url.path == "/state":
                source = view.source
                self._json({"mode": (view.scene or {}).get("mode"), **(source.snapshot() if source else {"t": 0.0})})
            elif url.path == "/recording" and hasattr(view.source, "everything"):
                self._json(view.source.everything())
            elif url.path == "/favicon.ico":
                self._send(b"", "image/x-icon", HTTPStatus.NO_CONTENT)
            elif url.path == "/events":
                self._events()
            else:
                self._json({"error": f"no such page {url.path}"}, HTTPStatus.NOT_FOUND)
        except (BrokenPipeError, ConnectionResetError, TimeoutError, socket.timeout):
            pass  # the page went away, or stopped reading

    def do_POST(self):  # noqa: N802
        view = self.view
        if urlsplit(self.path).path != "/stop":
            return self._json({"error": "no such action"}, HTTPStatus.NOT_FOUND)
        if not (view.scene or {}).get("robot"):
            return self._json({"error": "only a robot trial has a Stop button"}, HTTPStatus.CONFLICT)
        if self.headers.get(STOP_HEADER) != "1":
            return self._json({"error": f"a stop needs the {STOP_HEADER} header"}, HTTPStatus.FORBIDDEN)
        first = not view.stop_requested.is_set()
        view.stop_requested.set()
        if first and view.source is not None and view.source.outcome is None:
            view.on_stop()
        self._json({"stopping": True})

    def _events(self) -> None:
        """The stream: a `scene` event for each trial (and first), then `data:` batches of what is new,
        from the trial's first frame the ring still holds."""
        view = self.view
        self.connection.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, STREAM_BUFFER)
        self.send_response(HTTPStatus.OK)
        self.send_header("Content-Type", "text/event-stream")
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        client = _Client(self.client_address)
        view.clients = [c for c in view.clients if c.open] + [client]  # (a long session's closed streams go)
        generation, changes, seq = None, 0, 0
        try:
            while not view.closing:
                if view.generation != generation:
                    generation, changes, seq, client.told_end = view.generation, 0, 0, False
                    self._event("scene", {"generation": generation})
                source = view.source
                if source is not None and hasattr(source, "frames_after"):
                    frames, seq, dropped = source.frames_after(seq)
                    client.dropped += dropped
                    every = source.transitions()
                    news = every[changes:]
                    changes = len(every)
                    outcome = source.outcome if not client.told_end else None
                    if frames or news or outcome is not None:
                        self._event(None, {"frames": frames, "changes": news, "outcome": outcome, "next": seq,
                                           "dropped": client.dropped})
                        client.sent += len(frames)
                        if outcome is not None:
                            client.told_end = True
                time.sleep(1.0 / STREAM_RATE)
        finally:
            client.open = False

    def _event(self, name: str | None, value) -> None:
        text = (f"event: {name}\n" if name else "") + "data: " + json.dumps(value, allow_nan=False) + "\n\n"
        self.wfile.write(text.encode())
        self.wfile.flush()
