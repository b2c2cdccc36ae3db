"""The exception hierarchy: one root, specific classes raised where they belong."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import manipulability as mp
from manipulability import cli
from manipulability.errors import (
    AssemblyError,
    ConvergenceError,
    InputError,
    ManipulabilityError,
    ModelError,
    SingularConfigurationError,
    UsageError,
    format_key_path,
)
from manipulability.mechanisms.stewart import GoughStewart


def test_every_exception_is_exported_and_derives_from_the_root() -> None:
    for cls in (AssemblyError, ConvergenceError, InputError, ModelError,
                SingularConfigurationError, UsageError):
        assert getattr(mp, cls.__name__) is cls
        assert issubclass(cls, ManipulabilityError)
    assert issubclass(AssemblyError, ConvergenceError)
    assert issubclass(ModelError, InputError) and issubclass(ModelError, ValueError)
    assert issubclass(UsageError, InputError)
    # a singular configuration or a solver failure is not a mistake in the input
    assert not issubclass(SingularConfigurationError, ValueError)
    assert not issubclass(ConvergenceError, ValueError)


def test_model_error_carries_its_key_path_as_data() -> None:
    exc = ModelError("joints[3].axis: an axis must have non-zero length",
                     key_path=("joints", 3, "axis"))
    assert exc.key_path == ("joints", 3, "axis")
    assert str(exc) == "joints[3].axis: an axis must have non-zero length"
    assert ModelError("no place").key_path == ()
    assert format_key_path(("task", "components", 1)) == "task.components[1]"
    assert format_key_path(("bodies", 0)) == "bodies[0]"
    assert format_key_path(()) == ""
    with pytest.raises(TypeError, match="key_path entries"):
        ModelError("x", key_path=("joints", 1.5))  # type: ignore[arg-type]
    # survives pickling (process pools, Dask workers)
    back = pickle.loads(pickle.dumps(exc))
    assert type(back) is ModelError and back.key_path == exc.key_path
    assert str(back) == str(exc)


def _stewart_at_singular_pose() -> tuple[GoughStewart, np.ndarray, np.ndarray]:
    # a flat platform in the base plane: every leg lies in one plane, so the platform
    # can move normal to it with the legs locked (J_inv has rank < 6)
    g = GoughStewart.paper_iv_c()
    pos = GoughStewart.paper_iv_c_home_position(1.0)
    pos = np.array([pos[0], pos[1], 0.0])
    return g, pos, np.eye(3)


def test_closed_form_inverse_at_a_singular_pose_raises_singular_configuration() -> None:
    g, pos, rot = _stewart_at_singular_pose()
    with pytest.raises(SingularConfigurationError, match="singular") as info:
        g.closed_form_jacobian(pos, rot)
    dec = info.value.decision
    assert dec is not None and int(dec.rank) < 6
    assert dec.rtol == mp.DEFAULT_RTOL
    assert "margin" in str(info.value)
    assert not isinstance(info.value, ValueError)
    # the same pose is a result, not an error, for the general analysis
    res = g.constrained_jacobians(pos, rot).analyze()
    assert res.is_singular


def test_singular_configuration_in_a_batch_names_the_index() -> None:
    g, pos, rot = _stewart_at_singular_pose()
    good = GoughStewart.paper_iv_c_home_position(1.0)
    with pytest.raises(SingularConfigurationError, match=r"at batch index \(1,\)") as info:
        g.closed_form_jacobian(np.stack([good, pos]), rot)
    assert info.value.decision is not None and info.value.decision.batch_shape == (2,)
    back = pickle.loads(pickle.dumps(info.value))
    assert type(back) is SingularConfigurationError and back.decision is not None


def test_closed_form_rtol_is_the_policy_and_can_be_set() -> None:
    g = GoughStewart.paper_iv_c()
    pos = GoughStewart.paper_iv_c_home_position(1.0)
    jf = g.closed_form_jacobian(pos, np.eye(3))
    assert jf.shape == (3, 6)
    # a tolerance near 1 calls every pose singular
    with pytest.raises(SingularConfigurationError):
        g.closed_form_jacobian(pos, np.eye(3), rtol=0.999)
    with pytest.raises(InputError, match=r"rtol must be a finite number in \[0, 1\)"):
        g.closed_form_jacobian(pos, np.eye(3), rtol=2.0)


def test_forward_kinematics_failure_is_an_assembly_and_a_convergence_error() -> None:
    g = GoughStewart.paper_iv_c()
    pos = GoughStewart.paper_iv_c_home_position(1.0)
    lengths = g.leg_lengths(pos, np.eye(3))
    with pytest.raises(AssemblyError) as info:
        g.forward_kinematics(10.0 * lengths, initial_position=pos, max_iter=2)
    assert isinstance(info.value, ConvergenceError)
    assert isinstance(info.value, ManipulabilityError)


def test_cli_usage_error_is_a_library_error_and_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.UsageError is UsageError
    assert cli.main(["analyze", "--no-such-flag"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--no-such-flag" in err
    with pytest.raises(UsageError) as info:
        cli._build_parser().parse_args(["analyze", "--no-such-flag"])
    assert isinstance(info.value, InputError)
