import os

import matplotlib
import pytest

matplotlib.use("Agg")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from hyperdvrp.core._instance import shipped_path  # noqa: E402


@pytest.fixture
def c50_text() -> str:
    return shipped_path("c50").read_text()
