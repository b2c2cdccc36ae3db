"""Test-suite configuration."""

from hypothesis import settings

# Property tests draw the same examples on every run, so a CI result is reproducible;
# set HYPOTHESIS_PROFILE=explore locally to search with fresh random examples.
settings.register_profile("default", derandomize=True, deadline=None)
settings.register_profile("explore", derandomize=False, deadline=None, max_examples=300)
settings.load_profile(__import__("os").environ.get("HYPOTHESIS_PROFILE", "default"))
