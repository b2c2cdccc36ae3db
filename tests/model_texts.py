"""Small model-file texts shared by the model-file tests (one home, not copies)."""

from __future__ import annotations

#: A valid two-joint model file (TOML): the base the malformed variants edit.
GOOD = """\
format_version = 1
name = "pendulum-pair"
bodies = ["a", "b"]

[[joints]]
name = "j1"
type = "revolute"
parent = "ground"
child = "a"
axis = [0, 0, 1]
active = true

[[joints]]
name = "j2"
type = "revolute"
parent = "a"
child = "b"
origin = { xyz = [1, 0, 0] }
axis = [0, 0, 1]

[task]
body = "b"
point = [1, 0, 0]
components = ["vx", "vy"]
"""
