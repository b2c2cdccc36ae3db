"""The library's exceptions.

Every error the library raises on purpose derives from :class:`ManipulabilityError`:

* :class:`InputError` (also a :class:`ValueError`, so code that already catches
  ``ValueError`` keeps working) — an argument has the wrong shape, type or value;

  * :class:`ModelError` — a mechanism description is invalid; it carries the
    key path of the offending entry as data (:attr:`ModelError.key_path`);
  * :class:`UsageError` — a command-line mistake (the CLI exits with code 2);

* :class:`SingularConfigurationError` — the operation needs a regular
  configuration and this one is singular (a closed-form inverse at a singular
  pose); it carries the :class:`~manipulability.linalg.RankDecision` that found it;
* :class:`ConvergenceError` — an iterative solver did not converge;

  * :class:`AssemblyError` — the loop closures of a mechanism have no solution
    the solver could find (assembly, forward kinematics);

* :class:`StoreError` — a sweep store cannot be read or written (a full disk, no
  permission); the finished chunks are kept and a later run resumes.

A singular configuration is a *result* of :func:`manipulability.analyze`, never an
error; :class:`SingularConfigurationError` is raised only by operations that have
no answer there (and say which analysis to use instead).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover
    from .linalg import RankDecision

__all__ = [
    "AssemblyError",
    "ConvergenceError",
    "InputError",
    "KeyPath",
    "ManipulabilityError",
    "ModelError",
    "SingularConfigurationError",
    "StoreError",
    "UsageError",
    "format_key_path",
]

#: A path into a mechanism description: keys (str) and list indices (int),
#: e.g. ``("joints", 3, "axis")`` for ``joints[3].axis``.
KeyPath = tuple[str | int, ...]


def format_key_path(key_path: Sequence[str | int]) -> str:
    """``("joints", 3, "axis")`` → ``"joints[3].axis"`` (the spelling of messages)."""
    out = ""
    for part in key_path:
        if isinstance(part, int) and not isinstance(part, bool):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out


class ManipulabilityError(Exception):
    """Root of every exception raised deliberately by ``manipulability``."""


class InputError(ManipulabilityError, ValueError):
    """An argument has the wrong shape, type or value.

    The message says what was expected and what arrived.
    """


class ModelError(InputError):
    """A mechanism description (Python objects or a model file) is invalid.

    Parameters
    ----------
    message : str
        What is wrong, readable on its own (it usually starts with the key path).
    key_path : sequence of str and int, optional
        Where: the keys and list indices leading to the offending entry, relative to
        the object whose construction failed — the document for a model file
        (``("joints", 3, "axis")``), the mechanism for
        :class:`~manipulability.multibody.Mechanism`, the joint itself for a
        :class:`~manipulability.multibody.Joint` (``("axis",)``). Empty when the
        error is about the whole description or the place is not known.

    Attributes
    ----------
    key_path : tuple of str and int
    """

    def __init__(self, message: str, *, key_path: Sequence[str | int] = ()) -> None:
        super().__init__(message)
        path = tuple(key_path)
        for part in path:
            if not isinstance(part, (str, int)) or isinstance(part, bool):
                raise TypeError(f"key_path entries must be str or int; got {part!r}")
        self.key_path: KeyPath = path

    def __reduce__(self) -> tuple[Any, ...]:
        # keep key_path through pickling (process pools, Dask workers)
        return (_rebuild_model_error, (type(self), str(self), self.key_path))


def _rebuild_model_error(cls: type[ModelError], message: str, key_path: KeyPath) -> ModelError:
    return cls(message, key_path=key_path)


class UsageError(InputError):
    """A command-line mistake; ``manip`` prints it on one line and exits with code 2."""


class SingularConfigurationError(ManipulabilityError):
    """The configuration is singular where the operation needs a regular one.

    Raised, for example, by a closed-form inverse Jacobian at a singular pose. The
    rank decision that found the singularity (with its tolerance and margin) is
    attached; classify the configuration with :func:`manipulability.analyze`.

    Parameters
    ----------
    message : str
    decision : RankDecision, optional
        The decision that found the configuration singular.

    Attributes
    ----------
    decision : RankDecision or None
    """

    def __init__(self, message: str, *, decision: RankDecision | None = None) -> None:
        super().__init__(message)
        self.decision = decision

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild_singular, (type(self), str(self), self.decision))


def _rebuild_singular(cls: type[SingularConfigurationError], message: str,
                      decision: RankDecision | None) -> SingularConfigurationError:
    return cls(message, decision=decision)


class ConvergenceError(ManipulabilityError):
    """An iterative solver did not converge (the message gives the residual reached)."""


class AssemblyError(ConvergenceError):
    """A mechanism cannot be assembled (its loop closures have no solution there, or
    none the solver found from its initial guess)."""


class StoreError(ManipulabilityError):
    """A sweep store cannot be read or written: a full disk, no permission, a folder
    that vanished. The message names the file and the reason; finished chunks are
    kept, so running the sweep again resumes where it stopped."""
