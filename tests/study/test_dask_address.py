"""A Dask scheduler address that is no address, or a server there that is not Dask, is one ExecutorError
before the study starts (the CLI prints it as one line, exit 2) — never a traceback or a hang."""

import socket
import threading
import time

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("distributed")

from proactive_hri.runtime.study.executors import ExecutorError, make_executor, probe_scheduler  # noqa: E402


@given(st.text(st.characters(blacklist_characters=":/\x00", blacklist_categories=("Cs",)), max_size=20))
def test_text_without_a_port_is_not_an_address(text):
    with pytest.raises(ExecutorError, match="not a scheduler address"):
        probe_scheduler(text, 1.0)


@given(st.text(st.characters(blacklist_characters="0123456789]\x00", blacklist_categories=("Cs",)), min_size=1, max_size=8))
def test_a_port_that_is_no_number_is_not_an_address(port):
    with pytest.raises(ExecutorError, match="not a scheduler address"):
        probe_scheduler(f"tcp://127.0.0.1:{port}", 1.0)


@pytest.fixture
def silent_server():
    """A TCP server on loopback that accepts and never says a word."""
    server = socket.create_server(("127.0.0.1", 0))
    held = []

    def accept():
        while True:
            try:
                conn, _ = server.accept()
            except OSError:
                return
            held.append(conn)

    threading.Thread(target=accept, daemon=True).start()
    yield f"tcp://127.0.0.1:{server.getsockname()[1]}"
    server.close()
    for conn in held:
        conn.close()


def test_a_silent_server_is_no_scheduler(silent_server):
    executor = make_executor("dask", 1, silent_server, 1)
    with pytest.raises(ExecutorError, match="no Dask scheduler answered"):
        executor.start()
    assert executor.client is None


def _talking_server(answer: bytes):
    """A TCP server on loopback that answers every connection with `answer`, then closes it."""
    server = socket.create_server(("127.0.0.1", 0))

    def serve():
        while True:
            try:
                conn, _ = server.accept()
            except OSError:
                return
            with conn:
                conn.sendall(answer)

    threading.Thread(target=serve, daemon=True).start()
    return server


def test_a_web_server_is_no_scheduler():
    """An HTTP server's reply, read as Dask's frame lengths, asked numpy for exabytes: named as no Dask."""
    server = _talking_server(b"HTTP/1.0 200 OK\r\nContent-Type: text/plain\r\n\r\nhello\n")
    try:
        with pytest.raises(ExecutorError, match="the server there is not a Dask scheduler"):
            probe_scheduler(f"tcp://127.0.0.1:{server.getsockname()[1]}", 1.0)
    finally:
        server.close()


@settings(max_examples=25, deadline=None)
@given(st.binary(min_size=1, max_size=64))
def test_any_other_servers_answer_is_one_error_in_seconds(answer):
    server = _talking_server(answer)
    start = time.monotonic()
    try:
        with pytest.raises(ExecutorError, match="not a Dask scheduler|no Dask scheduler answered|cannot reach"):
            probe_scheduler(f"tcp://127.0.0.1:{server.getsockname()[1]}", 0.5)
    finally:
        server.close()
    assert time.monotonic() - start < 5.0  # the probe's bound is twice its timeout; the rest is a loaded machine
