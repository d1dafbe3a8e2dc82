"""Every scheduler address answers within --connect-timeout: listeners on 127.0.0.1 only."""

from __future__ import annotations

import socket
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

import pytest

from helpers import one_line_error, run_cli
from hyperdvrp.experiments import SchedulerError, probe_scheduler

TIMEOUT = 1.5
#: what "within the timeout plus a few seconds" means here
SLACK = 4.0


@contextmanager
def listener(serve: Callable[[socket.socket], None]) -> Iterator[str]:
    """A TCP server on 127.0.0.1 that runs ``serve`` on each connection; yields its tcp:// address."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)
    srv.settimeout(0.1)
    stop = threading.Event()
    conns: list[socket.socket] = []

    def loop() -> None:
        while not stop.is_set():
            try:
                conn, _ = srv.accept()
            except OSError:
                continue
            conns.append(conn)
            threading.Thread(target=serve, args=(conn,), daemon=True).start()

    thread = threading.Thread(target=loop, daemon=True)
    thread.start()
    try:
        yield f"tcp://127.0.0.1:{srv.getsockname()[1]}"
    finally:
        stop.set()
        thread.join()
        for c in conns:
            c.close()
        srv.close()


def silent(conn: socket.socket) -> None:
    time.sleep(30)


def http(conn: socket.socket) -> None:  # an HTTP server waits for the request, as the dashboard does
    conn.settimeout(30)
    try:
        conn.recv(1024)
        conn.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n")
    except OSError:
        pass


def garbage(conn: socket.socket) -> None:  # a length prefix of 2^64-1 made Dask try to allocate it
    try:
        conn.sendall(b"\xff" * 64)
        time.sleep(5)
    except OSError:
        pass


def closes(conn: socket.socket) -> None:
    conn.close()


def _free_port() -> int:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


@pytest.mark.parametrize(
    "serve,needle",
    [
        (silent, "sent no Dask handshake"),
        (http, "sent no Dask handshake"),
        (garbage, "answered, but not as a Dask scheduler"),
        (closes, "closed the connection without a Dask handshake"),
    ],
)
def test_a_listener_that_is_not_a_scheduler_is_told_within_the_timeout(serve, needle):
    with listener(serve) as address:
        started = time.monotonic()
        with pytest.raises(SchedulerError, match=needle):
            probe_scheduler(address, TIMEOUT)
        assert time.monotonic() - started < TIMEOUT + SLACK


def test_nobody_listening():
    with pytest.raises(SchedulerError, match="cannot reach the Dask scheduler"):
        probe_scheduler(f"tcp://127.0.0.1:{_free_port()}", TIMEOUT)


def run_on_scheduler(capsys, tmp_path, address: str) -> str:
    """The one-line error of greedy on c50 sent to the scheduler at ``address``, with TIMEOUT to connect."""
    argv = ["experiment", "run", "--instances", "c50", "--algorithms", "greedy", "--scheduler", address,
            "--connect-timeout", str(TIMEOUT), "--store", str(tmp_path / "s.sqlite")]
    return one_line_error(*run_cli(capsys, argv)[::2])


@pytest.mark.parametrize(
    "address,needle",
    [
        ("inproc://127.0.0.1/1/1", "inproc:// address names a scheduler inside another Python process"),
        ("tls://127.0.0.1:8786", "tls:// is not supported (TLS needs client certificates"),
        ("ucx://127.0.0.1:8786", "ucx:// is not supported"),
        ("tcp://127.0.0.1", "expected tcp://HOST:PORT"),
        ("nonsense", "expected tcp://HOST:PORT"),
    ],
)
def test_unsupported_schemes_and_bad_addresses_are_one_line(capsys, tmp_path, address, needle):
    started = time.monotonic()
    line = run_on_scheduler(capsys, tmp_path, address)
    assert needle in line
    assert time.monotonic() - started < TIMEOUT + SLACK
    assert not (tmp_path / "s.sqlite").exists()


@pytest.mark.parametrize("value", ["-1", "nan", "inf", "0", "1e9"])
def test_bad_timeouts_are_one_line(capsys, tmp_path, value):
    line = one_line_error(
        *run_cli(
            capsys,
            [
                "experiment",
                "run",
                "--scheduler",
                "tcp://127.0.0.1:8786",
                "--connect-timeout",
                value,
                "--store",
                str(tmp_path / "s.sqlite"),
            ],
        )[::2]
    )
    assert "the timeout must be a number of seconds in (0, 3600]" in line


def test_the_cli_answers_for_an_http_server_within_the_timeout(capsys, tmp_path):
    with listener(http) as address:
        started = time.monotonic()
        line = run_on_scheduler(capsys, tmp_path, address)
        assert time.monotonic() - started < TIMEOUT + SLACK
    assert "is not a Dask scheduler" in line and address in line
    assert not (tmp_path / "s.sqlite").exists()


def test_a_real_scheduler_passes_the_probe():
    import asyncio

    from distributed import Scheduler

    async def main() -> None:
        async with Scheduler(host="127.0.0.1", port=0, dashboard_address=None) as s:
            await asyncio.get_running_loop().run_in_executor(None, probe_scheduler, s.address, TIMEOUT)

    asyncio.run(main())
