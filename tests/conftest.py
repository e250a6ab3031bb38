"""Test-session settings: the turn follower's on-disk design cache
(``workbench.control.design_store``) goes to a folder of this session, so that tests
design their nodes afresh and never write to the user's cache."""

from __future__ import annotations

import os

import pytest


@pytest.fixture(scope="session", autouse=True)
def _session_design_cache(tmp_path_factory: pytest.TempPathFactory):
    previous = os.environ.get("WORKBENCH_CACHE_DIR")
    os.environ["WORKBENCH_CACHE_DIR"] = str(tmp_path_factory.mktemp("workbench-cache"))
    yield
    if previous is None:
        os.environ.pop("WORKBENCH_CACHE_DIR", None)
    else:
        os.environ["WORKBENCH_CACHE_DIR"] = previous
