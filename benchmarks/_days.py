"""Generated days named by their recipe, so every benchmark script means the same day by one name.

``uniform-n1000-s1`` is :func:`hyperdvrp.core.generate_day` with ``n=1000,
layout="uniform", seed=1`` and the generator's defaults for the rest; any
other name is a shipped benchmark or an instance file.
"""

from __future__ import annotations

import re

from hyperdvrp.core import Instance, generate_day, load_instance

LAYOUTS = ("uniform", "clustered", "mixed")
_NAME = re.compile(r"^(?P<layout>uniform|clustered|mixed)-n(?P<n>\d+)-s(?P<seed>\d+)$")


def day_name(layout: str, n: int, seed: int) -> str:
    return f"{layout}-n{n}-s{seed}"


def load_day(name: str) -> Instance:
    """The generated day ``name`` names (``mixed-n500-s2``), else the benchmark or file ``name``."""
    m = _NAME.match(name)
    if m is None:
        return load_instance(name)
    return generate_day(int(m["n"]), layout=m["layout"], seed=int(m["seed"]), name=name)
