"""Default configurations of a mechanism: where ``manip analyze FILE`` assembles it.

A model file may carry a configuration (``[configuration]``, docs/models.md): an
assembled one, used as it is, or an initial guess of the assembly. Without one —
or when the guess does not assemble — :func:`default_configuration` tries a fixed
list of seeds (the file's guess or all zeros first, then seeds drawn from
``numpy.random.default_rng(0)``) and keeps the first that assembles to a pose that
is neither unstable nor unmanipulable; the answer is the same on every run. (All
zeros is often a folded, singular pose: the five-bar's two proximal links on the
base line.)

:func:`configuration_from_active` completes the coordinates of the active joints
alone (``--config`` with one number per active joint): the passive ones are solved,
starting from the default configuration.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import AssemblyError, InputError

FloatArray = NDArray[np.float64]

__all__ = ["N_SEEDS", "SEED_RANGE", "configuration_from_active", "default_configuration"]

#: How many seeds :func:`default_configuration` tries after the first guess.
N_SEEDS = 48
#: Seeds are uniform in ``[-SEED_RANGE, SEED_RANGE]`` per coordinate (radians or
#: metres).
SEED_RANGE = 1.5


def _seeds(mech: Any, first: FloatArray | None, active_values: FloatArray | None) -> FloatArray:
    n = int(mech.n)
    rng = np.random.default_rng(0)
    seeds = rng.uniform(-SEED_RANGE, SEED_RANGE, size=(N_SEEDS, n))
    start = np.zeros(n) if first is None else np.asarray(first, dtype=float)
    out = np.vstack([start[None, :], seeds])
    if active_values is not None:
        out[:, np.asarray(mech.active_mask)] = active_values
    return out


def _regular(mech: Any, q: FloatArray) -> NDArray[np.bool_]:
    """Which rows of ``q`` are neither unstable nor unmanipulable."""
    res = mech.jacobians(q).analyze()
    return ~(np.asarray(res.is_unstable) | np.asarray(res.is_unmanipulable))


def _search(mech: Any, first: FloatArray | None, active_values: FloatArray | None,
            what: str) -> FloatArray:
    seeds = _seeds(mech, first, active_values)
    if not (mech.loops or mech.contacts):
        return np.asarray(seeds[0])
    asm = mech.assemble(seeds, strict=False)
    ok = np.asarray(asm.converged, dtype=bool)
    if not np.any(ok):
        raise AssemblyError(f"{what}: none of {len(seeds)} seeds assembles the mechanism "
                            f"(smallest closure residual {float(np.min(asm.residual)):.2e}); "
                            "give a configuration that closes its loops")
    q = np.asarray(asm.q)[ok]
    regular = _regular(mech, q)
    return np.array(q[int(np.argmax(regular))] if np.any(regular) else q[0])


def default_configuration(mech: Any, configuration: ArrayLike | None = None, *,
                          assembled: bool = False) -> FloatArray:
    """The configuration a mechanism is analysed at when none is given.

    Parameters
    ----------
    mech : Mechanism
    configuration : array_like, shape (n,), optional
        The model file's configuration.
    assembled : bool
        Whether ``configuration`` already closes every loop (then it is returned as
        it is, after a check of the closure).

    Returns
    -------
    ndarray, shape (n,)
        An assembled configuration: the given one, or the first seed that
        assembles to a pose that is neither unstable nor unmanipulable (the first
        that assembles at all when every one is singular).

    Raises
    ------
    AssemblyError
        No seed assembles the mechanism.
    """
    first = None if configuration is None else mech.check_q(configuration)
    if first is not None and assembled:
        residual = mech.residual(first)
        if max(residual.values(), default=0.0) < 1e-8:
            return np.array(first)
    if first is not None and (mech.loops or mech.contacts):
        try:
            asm = mech.assemble(first)
            q = np.asarray(asm.q)
            if bool(_regular(mech, q[None, :])[0]):
                return q
        except AssemblyError:
            pass
    return _search(mech, first, None, getattr(mech, "name", "mechanism"))


def configuration_from_active(mech: Any, active_values: ArrayLike,
                              configuration: ArrayLike | None = None, *,
                              assembled: bool = False) -> FloatArray:
    """Coordinates with the active ones given and the passive ones solved.

    The assembly starts from the default configuration (:func:`default_configuration`
    of ``configuration``); when it does not converge from there, from the seeds.

    Raises
    ------
    InputError
        ``active_values`` does not have one number per active coordinate.
    AssemblyError
        No start assembles the mechanism at these active values.
    """
    act = np.asarray(mech.active_mask)
    av = np.asarray(active_values, dtype=float)
    if av.shape != (int(act.sum()),):
        raise InputError(f"expected {int(act.sum())} active coordinates; got shape {av.shape}")
    start = default_configuration(mech, configuration, assembled=assembled)
    try:
        return np.asarray(mech.assemble(start, active_values=av).q)
    except AssemblyError:
        return _search(mech, start, av, getattr(mech, "name", "mechanism"))
