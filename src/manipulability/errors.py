"""The library's exceptions.

Every error the library raises on purpose derives from :class:`ManipulabilityError`.
Errors caused by the caller's input also derive from :class:`ValueError`, so code
that already catches ``ValueError`` keeps working.
"""

from __future__ import annotations

__all__ = [
    "AssemblyError",
    "InputError",
    "ManipulabilityError",
    "ModelError",
]


class ManipulabilityError(Exception):
    """Root of every exception raised deliberately by ``manipulability``."""


class InputError(ManipulabilityError, ValueError):
    """An argument has the wrong shape, type or value.

    The message says what was expected and what arrived.
    """


class ModelError(InputError):
    """A mechanism description (Python objects or a model file) is invalid."""


class AssemblyError(ManipulabilityError):
    """A mechanism cannot be assembled (its loop closures have no solution there)."""
