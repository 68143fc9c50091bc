"""Hostile input to the browser view: scene names that are HTML, and other web pages.

Real headless Chromium (see ``chromium_page``), real websocket clients (the
``websockets`` package, and handshakes written by hand on a socket) and a local
HTTP listener standing in for the attacker's server. Every wait is on a condition
(a page state, a request reaching the listener, the server closing the socket).
"""

from __future__ import annotations

import base64
import http.client
import http.server
import os
import socket
import struct
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
import viser
import websockets.exceptions
import websockets.sync.client
import zstandard
from chromium_page import VIEWPORT, launch_chromium

from jampin.browser.serve import view
from jampin.files.scene_file import SceneFileError, load

BLOCK_IN_PALM = Path(__file__).resolve().parents[1] / "jampin" / "scenes" / "files" / "block_in_palm.toml"
PROTOCOL = f"viser-v{viser.__version__}"
FLAG_NAME = "```</pre><img src=x onerror=window.jampinPwned=1>"  # breaks out of markdown and <pre>


class Listener(http.server.ThreadingHTTPServer):
    """The attacker's server on 127.0.0.1: records every path asked for, serves ``pages``."""

    def __init__(self) -> None:
        super().__init__(("127.0.0.1", 0), ListenerHandler)
        self.port = self.server_address[1]
        self.paths: list[str] = []
        self.pages: dict[str, str] = {}
        self.asked = threading.Condition()

    def wait_for_path(self, path: str, timeout: float) -> None:
        """Block until ``path`` was asked for; fail after ``timeout`` s."""
        with self.asked:
            if not self.asked.wait_for(lambda: path in self.paths, timeout):
                pytest.fail(f"timed out after {timeout:g} s waiting for a request to {path}")


class ListenerHandler(http.server.BaseHTTPRequestHandler):
    server: Listener

    def do_GET(self) -> None:
        body = self.server.pages.get(self.path, "").encode()
        self.send_response(200)
        self.send_header("Content-Type", "text/html")
        self.send_header("Access-Control-Allow-Origin", "*")
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)
        with self.server.asked:
            self.server.paths.append(self.path)
            self.server.asked.notify_all()

    def log_message(self, *args) -> None:
        pass


@contextmanager
def listening() -> Iterator[Listener]:
    listener = Listener()
    thread = threading.Thread(target=listener.serve_forever, daemon=True)
    thread.start()
    try:
        yield listener
    finally:
        listener.shutdown()
        listener.server_close()


@pytest.fixture(scope="module")
def chromium():
    yield from launch_chromium()


@pytest.fixture(scope="module")
def served():
    """block_in_palm served once for the connection tests: (viewer, port, token)."""
    viewer = view("block_in_palm")
    try:
        yield viewer, viewer.server.get_port(), viewer.guard.token
    finally:
        viewer.close()


def fetch_name(port: int) -> str:
    return f"<img src=x onerror=fetch('http://127.0.0.1:{port}/pwned')>"


def hostile_scene(folder: Path, port: int) -> Path:
    """block_in_palm.toml with contacts (and the scene) named by HTML with script handlers."""
    text = BLOCK_IN_PALM.read_text()
    text = text.replace('name = "left_palm"', f'name = "{fetch_name(port)}"')
    text = text.replace('name = "finger"', f'name = "{FLAG_NAME}"')
    text = text.replace('name = "block_in_palm"', 'name = "<b onmouseover=alert(1)>xss</b>"')
    path = folder / "xss.toml"
    path.write_text(text)
    return path


# -- scene names on the page -------------------------------------------------------------------


def test_scene_names_are_shown_as_text_and_never_run(chromium, tmp_path):
    """`jampin view xss.toml --param x=0.8:0.9:2`: the names show as text, their handlers never run.

    The control: an unescaped <img onerror> sent afterwards through the same viser HTML
    element does run (the listener sees /control), so the page did render HTML and had
    processed every earlier message (one ordered websocket) when /pwned was still absent.
    """
    with listening() as listener:
        viewer = view(hostile_scene(tmp_path, listener.port), parameter="x", values=[0.8, 0.9])
        try:
            page = chromium.new_page(viewport=VIEWPORT)
            page.goto(viewer.url)
            page.get_by_text("analysis at this position").click()
            page.wait_for_function(
                "() => document.body.innerText.includes('contact intensities')", timeout=60_000
            )
            viewer.server.gui.add_html(
                f"<img src=x onerror=\"fetch('http://127.0.0.1:{listener.port}/control')\">"
            )
            listener.wait_for_path("/control", 30)
            assert "/pwned" not in listener.paths
            assert page.evaluate("window.jampinPwned") is None
            assert page.locator("img[src=x]").count() == 1  # the control's alone
            text = page.inner_text("body")
            name = fetch_name(listener.port)
            assert f"contacts at fault (larger balls): {name}, right_palm, {FLAG_NAME}" in text
            assert f"first-order stability condition 3 fails at {name}" in text  # explain()
            assert "<b onmouseover=alert(1)>xss</b>" in text  # the title
            page.close()
        finally:
            viewer.close()


def test_a_parameter_cannot_be_named_with_html(tmp_path):
    """Parameter names are identifiers (they are also escaped on the page)."""
    path = tmp_path / "xss_parameter.toml"
    path.write_text(BLOCK_IN_PALM.read_text().replace("\nx = 0.3", '\n"<img src=x>" = 0.3'))
    with pytest.raises(SceneFileError, match="must be an identifier"):
        load(path)


# -- who may connect ---------------------------------------------------------------------------


def handshake(port: int, path: str, host: str, origin: str | None) -> bytes:
    """A websocket opening handshake written by hand; everything the server sent until it
    closed the connection (a refusal closes it; an accepted one would time out after 10 s)."""
    key = base64.b64encode(os.urandom(16)).decode()
    lines = [
        f"GET {path} HTTP/1.1", f"Host: {host}", "Upgrade: websocket", "Connection: Upgrade",
        f"Sec-WebSocket-Key: {key}", "Sec-WebSocket-Version: 13", f"Sec-WebSocket-Protocol: {PROTOCOL}",
    ] + ([f"Origin: {origin}"] if origin is not None else [])
    received = b""
    with socket.create_connection(("127.0.0.1", port), timeout=10) as sock:
        sock.sendall(("\r\n".join(lines) + "\r\n\r\n").encode())
        while chunk := sock.recv(65536):
            received += chunk
    return received


@pytest.mark.parametrize(
    ("host", "origin", "token"),
    [
        ("evil.example:{port}", "http://evil.example:{port}", True),  # DNS rebinding
        ("evil.example", "http://evil.example", True),
        ("127.0.0.1:{port}", "http://evil.example", True),  # another site's page
        ("127.0.0.1:{port}", "http://127.0.0.1:1", True),  # another port of this machine
        ("127.0.0.1:{port}", "null", True),
        ("127.0.0.1:{port}", None, True),
        ("127.0.0.1:{port}", "http://127.0.0.1:{port}", False),  # same origin, no token
    ],
    ids=["rebinding", "foreign-host", "foreign-origin", "other-port", "null-origin", "no-origin",
         "no-token"],
)
def test_foreign_connections_are_refused_before_any_scene_data(served, host, origin, token):
    viewer, port, secret = served
    path = f"/{secret}" if token else "/"
    origin = origin.format(port=port) if origin is not None else None
    reply = handshake(port, path, host.format(port=port), origin)
    assert reply.startswith(b"HTTP/1.1 403 Forbidden\r\n"), reply[:200]
    assert b"jampin view:" in reply and b"left_palm" not in reply and len(reply) < 1000
    assert viewer.server.get_clients() == {}


def test_wrong_token_is_refused_by_a_real_client(served):
    viewer, port, secret = served
    for path in ("/", f"/{secret[:-1]}", f"/x{secret}", f"/{secret}x"):
        with pytest.raises(websockets.exceptions.InvalidStatus) as refused:
            websockets.sync.client.connect(
                f"ws://127.0.0.1:{port}{path}", origin=f"http://127.0.0.1:{port}",
                subprotocols=[PROTOCOL], open_timeout=10,
            )
        assert refused.value.response.status_code == 403
    assert viewer.server.get_clients() == {}


@pytest.mark.parametrize("host", ["127.0.0.1", "localhost"])
def test_the_same_origin_with_the_token_streams_the_scene(served, host):
    _, port, secret = served
    sock = socket.create_connection(("127.0.0.1", port), timeout=10)
    sock.settimeout(None)  # websockets' own timeouts apply
    with websockets.sync.client.connect(
        f"ws://{host}:{port}/{secret}", sock=sock, origin=f"http://{host}:{port}",
        subprotocols=[PROTOCOL], open_timeout=10,
    ) as client:
        received = b""
        end = time.monotonic() + 60
        while b"left_palm" not in received:  # the contacts' labels: the scene is streamed
            received += msgpack_part(client.recv(timeout=max(end - time.monotonic(), 0.01)))


def msgpack_part(message: bytes) -> bytes:
    """The msgpack of one viser websocket message (8-byte sizes, then zstd; see viser's
    ``_message_producer``), where the scene's strings are plain bytes."""
    size, packed = struct.unpack_from("<QQ", message)
    return zstandard.ZstdDecompressor().decompress(message[16 : 16 + packed], max_output_size=size)


def test_the_page_needs_the_token_and_the_host(served):
    _, port, secret = served

    def get(path: str, host: str) -> http.client.HTTPResponse:
        connection = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
        connection.putrequest("GET", path, skip_host=True)
        connection.putheader("Host", host)
        connection.endheaders()
        response = connection.getresponse()
        response.read()
        connection.close()
        return response

    assert get(f"/{secret}/", f"127.0.0.1:{port}").status == 200
    assert get(f"/{secret}/", f"localhost:{port}").status == 200
    moved = get(f"/{secret}", f"127.0.0.1:{port}")
    assert moved.status == 302 and moved.getheader("Location") == f"/{secret}/"
    assert get("/", f"127.0.0.1:{port}").status == 403
    assert get(f"/{secret}/", f"evil.example:{port}").status == 403


def test_another_page_in_the_browser_cannot_connect_even_with_the_token(chromium, served):
    """A page from another origin (here 127.0.0.1 on the listener's port) opens the websocket:
    Chromium sends its Origin, the view refuses the handshake, the page sees only a close."""
    viewer, port, secret = served
    with listening() as listener:
        listener.pages["/evil"] = (
            "<script>const ws = new WebSocket("
            f"'ws://127.0.0.1:{port}/{secret}', ['{PROTOCOL}']);"
            "ws.onopen = () => { window.result = 'open'; };"
            "ws.onmessage = () => { window.result = 'data'; };"
            "ws.onclose = (e) => { window.result = window.result || 'closed ' + e.code; };"
            "</script>"
        )
        page = chromium.new_page()
        page.goto(f"http://127.0.0.1:{listener.port}/evil")
        page.wait_for_function("() => window.result !== undefined", timeout=30_000)
        assert page.evaluate("window.result") == "closed 1006"
        assert viewer.server.get_clients() == {}
        page.close()
