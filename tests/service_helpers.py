"""An in-process dispatch server on 127.0.0.1 (uvicorn in a thread) for the service tests."""

from __future__ import annotations

import threading
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

import uvicorn

from hyperdvrp.service.app import create_app


@contextmanager
def live_server(store: Path, **kw) -> Iterator[str]:
    """Serve ``store`` on a free loopback port; yields the base URL."""
    config = uvicorn.Config(create_app(store, **kw), host="127.0.0.1", port=0, log_level="warning",
                            timeout_graceful_shutdown=1, lifespan="on")
    server = uvicorn.Server(config)
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 60
    while not server.started:
        if not thread.is_alive() or time.monotonic() > deadline:
            raise RuntimeError("the test server did not start")
        time.sleep(0.02)
    port = server.servers[0].sockets[0].getsockname()[1]
    try:
        yield f"http://127.0.0.1:{port}"
    finally:
        server.should_exit = True
        thread.join(30)
