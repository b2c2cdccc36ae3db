"""The hostile-input corpus: data for tests/test_hostile.py."""
