"""Input checks shared by the algorithm modules: refuse bad arrays where they enter.

Each check raises ``ValueError`` naming the argument, the expected shape and the units, so a
caller (the node answers a bad request with the message) can tell what to fix.
"""
from __future__ import annotations

import numpy as np

__all__ = ["check_matrix", "check_vector", "check_int", "check_weight", "check_fitted"]


def check_matrix(a, name: str, d: int | None = None, units: str = "", min_rows: int = 0,
                 finite: bool = True) -> np.ndarray:
    """``a`` as a float64 (n, d) array, or ValueError.

    Parameters
    ----------
    a : array-like
    name : str, the argument's name in the message
    d : int or None, required number of columns (None: any)
    units : str, units named in the message (e.g. ``"metres"``)
    min_rows : int, fewest rows accepted
    finite : bool, refuse NaN and inf

    Returns
    -------
    (n, d) float64
    """
    arr = np.asarray(a, dtype=np.float64)
    unit = f" {units}" if units else ""
    if arr.ndim != 2 or (d is not None and arr.shape[1] != d) or len(arr) < min_rows:
        want = f"(n, {d})" if d is not None else "(n, D)"
        rows = f" with n >= {min_rows}" if min_rows else ""
        raise ValueError(f"{name}: expected {want} float array{unit}{rows}, got shape {arr.shape}")
    if finite and not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains NaN or inf")
    return arr


def check_vector(a, name: str, d: int, units: str = "", finite: bool = True) -> np.ndarray:
    """``a`` as a float64 (d,) array, or ValueError (see :func:`check_matrix`)."""
    arr = np.asarray(a, dtype=np.float64)
    if arr.shape != (d,):
        unit = f" {units}" if units else ""
        raise ValueError(f"{name}: expected ({d},) float array{unit}, got shape {arr.shape}")
    if finite and not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains NaN or inf")
    return arr


def check_int(owner, names, minimum: int) -> None:
    """ValueError unless each attribute ``names`` of ``owner`` is an int >= ``minimum``."""
    for name in names:
        value = getattr(owner, name)
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
            raise ValueError(f"{name}: expected int >= {minimum}, got {value!r}")


def check_weight(owner, name: str) -> None:
    """ValueError unless attribute ``name`` of ``owner`` is None (chosen in ``fit``) or finite >= 0."""
    value = getattr(owner, name)
    if value is not None and not (np.isfinite(value) and value >= 0):
        raise ValueError(f"{name}: expected None or a finite float >= 0, got {value!r}")


def check_fitted(estimator, attribute: str) -> None:
    """RuntimeError unless ``estimator`` has the learned ``attribute`` (set by ``fit``)."""
    if not hasattr(estimator, attribute):
        raise RuntimeError(f"{type(estimator).__name__}: call fit before using the model")
