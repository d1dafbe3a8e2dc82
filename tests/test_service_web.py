"""The page engineer's hook: create_app calls hyperdvrp.web.live.mount(app) when that package exists."""

from __future__ import annotations

import importlib.machinery
import importlib.util
import sys
import types

import pytest

from hyperdvrp.service.app import create_app


def test_the_live_pages_are_mounted_when_hyperdvrp_web_exists(tmp_path, monkeypatch):
    mounted = []
    web = types.ModuleType("hyperdvrp.web")
    web.__spec__ = importlib.machinery.ModuleSpec("hyperdvrp.web", None, is_package=True)
    web.__path__ = []
    live = types.ModuleType("hyperdvrp.web.live")
    live.__spec__ = importlib.machinery.ModuleSpec("hyperdvrp.web.live", None)
    live.mount = lambda app: mounted.append(app)
    monkeypatch.setitem(sys.modules, "hyperdvrp.web", web)
    monkeypatch.setitem(sys.modules, "hyperdvrp.web.live", live)
    app = create_app(tmp_path / "s.sqlite")
    assert mounted == [app]


@pytest.mark.skipif(importlib.util.find_spec("hyperdvrp.web") is not None, reason="hyperdvrp.web is installed")
def test_without_hyperdvrp_web_there_are_no_pages(tmp_path):
    paths = {r.path for r in create_app(tmp_path / "s.sqlite").routes}
    assert "/days" in paths and "/" not in paths
