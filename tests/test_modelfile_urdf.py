"""Model files that include URDF trees by path (``[[urdf]]`` tables)."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from manipulability.errors import ModelError
from manipulability.importers import load_urdf
from manipulability.importers import urdf as urdf_importer
from manipulability.modelfile import load_model

DATA = Path(__file__).parent / "data"
Q = np.array([0.1, -0.3, 0.2, -2.0, 0.3, 1.6, 0.5])

TWO = """format_version = 1
name = "two-pandas"

[[urdf]]
path = "../robots/panda.urdf"
prefix = "left/"
tips = ["panda_hand_tcp"]
pose = { xyz = [0.0, 0.5, 0.0], rpy = [0.0, 0.0, 0.3] }

[[urdf]]
path = "../robots/panda.urdf"
prefix = "right/"
tips = ["panda_hand_tcp"]
pose = { xyz = [0.0, -0.5, 0.0] }

[task]
body = "left/panda_hand_tcp"
"""


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    (tmp_path / "robots").mkdir()
    (tmp_path / "models").mkdir()
    shutil.copy(DATA / "panda.urdf", tmp_path / "robots" / "panda.urdf")
    return tmp_path


def test_model_file_includes_two_placed_pandas(tree: Path) -> None:
    f = tree / "models" / "two.toml"
    f.write_text(TWO)
    mech = load_model(f)
    assert mech.n == 14 and sum(mech.active_mask) == 14
    from manipulability.spatial import make_transform, rotation_about

    ref = load_urdf(DATA / "panda.urdf", tips="panda_hand_tcp", prefix="left/",
                    base_pose=make_transform(rotation_about((0, 0, 1), 0.3), (0, 0.5, 0)))
    jac = mech.jacobians(np.r_[Q, Q])
    np.testing.assert_allclose(jac.J_T[:, :7], ref.system(Q).J_T, atol=1e-12)
    np.testing.assert_allclose(jac.J_T[:, 7:], 0.0)
    poses = mech.forward(np.r_[Q, Q])
    np.testing.assert_allclose(poses["right/panda_link0"][:3, 3], [0, -0.5, 0])


def test_include_errors_carry_the_key_path(tree: Path, monkeypatch) -> None:
    f = tree / "models" / "bad.toml"
    f.write_text(TWO.replace("../robots/panda.urdf", "../robots/nope.urdf", 1))
    with pytest.raises(ModelError, match=r"bad.toml.*urdf\[0\].path: URDF file "
                                         r"'../robots/nope.urdf' does not exist"):
        load_model(f)
    f.write_text(TWO.replace("../robots/panda.urdf", "../robots", 1))
    with pytest.raises(ModelError, match="is not a regular file"):
        load_model(f)
    if hasattr(os, "mkfifo"):
        os.mkfifo(tree / "robots" / "fifo.urdf")
        f.write_text(TWO.replace("../robots/panda.urdf", "../robots/fifo.urdf", 1))
        with pytest.raises(ModelError, match="is not a regular file"):
            load_model(f)
    monkeypatch.setattr(urdf_importer, "MAX_INCLUDE_BYTES", 100)
    f.write_text(TWO)
    with pytest.raises(ModelError, match="at most 100 bytes"):
        load_model(f)
    monkeypatch.undo()
    f.write_text(TWO.replace('tips = ["panda_hand_tcp"]', 'tips = ["hand"]', 1))
    with pytest.raises(ModelError, match=r"urdf\[0\]: tip 'hand' is not a link"):
        load_model(f)
    f.write_text(TWO.replace('prefix = "left/"', 'prefix = "left/"\ncolour = 1', 1))
    with pytest.raises(ModelError, match=r"urdf\[0\].colour: unknown key"):
        load_model(f)
    f.write_text(TWO.replace('tips = ["panda_hand_tcp"]', 'tips = ["panda_leftfinger", '
                             '"panda_rightfinger"]', 1))
    with pytest.raises(ModelError, match="mimic joints"):
        load_model(f)
