"""Test-suite configuration."""

import pytest
from hypothesis import settings

# Property tests draw the same examples on every run, so a CI result is reproducible;
# set HYPOTHESIS_PROFILE=explore locally to search with fresh random examples.
settings.register_profile("default", derandomize=True, deadline=None)
settings.register_profile("explore", derandomize=False, deadline=None, max_examples=300)
settings.load_profile(__import__("os").environ.get("HYPOTHESIS_PROFILE", "default"))


@pytest.fixture(autouse=True)
def _numpy_path_by_default(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every test starts on the pure numpy path whatever the shell exported
    (``MANIPULABILITY_NUMBA``); the tests of the compiled kernels switch it on
    themselves."""
    monkeypatch.setenv("MANIPULABILITY_NUMBA", "0")
