"""Trajectory helpers: the modified Hausdorff distance of Table 6.1 and constant velocity."""
from __future__ import annotations

import numpy as np

__all__ = ["modified_hausdorff", "constant_velocity", "resample"]


def modified_hausdorff(a, b, window: int = 5) -> float:
    """Modified Hausdorff distance with a temporal window (Sec. 6.3, "Trajectory Metric").

    For each point of one trajectory, the closest point of the other among those whose index
    differs by at most ``window``; the distances are averaged over the trajectory (normalised
    by its length), and the larger of the two directed averages is returned (Dubuisson and
    Jain 1994, restricted to a local window as in the thesis).

    Parameters
    ----------
    a : (n, k) float
    b : (m, k) float
        Same units as ``a`` (the result is in those units).
    window : int
        Half-width of the correspondence window, in samples (indices are rescaled when
        ``n != m``).

    Returns
    -------
    float, in the units of ``a`` and ``b``
    """
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if a.ndim != 2 or b.ndim != 2 or a.shape[1] != b.shape[1] or len(a) == 0 or len(b) == 0:
        raise ValueError(f"a, b: expected (n, k) and (m, k) non-empty, got {a.shape}, {b.shape}")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise ValueError("a, b: contain NaN or inf")
    if window < 0:
        raise ValueError(f"window: expected >= 0 samples, got {window}")
    d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    ia = np.arange(len(a))[:, None] * (len(b) - 1) / max(len(a) - 1, 1)
    ib = np.arange(len(b))[None, :]
    d = np.where(np.abs(ia - ib) <= window + 1e-9, d, np.inf)
    return float(max(np.mean(d.min(axis=1)), np.mean(d.min(axis=0))))


def constant_velocity(times, positions, future_times, fit_window_s: float = 0.5) -> np.ndarray:
    """Extrapolate with the mean velocity of the last ``fit_window_s`` seconds.

    Parameters
    ----------
    times : (n,) float, seconds, increasing
    positions : (n, k) float
    future_times : (m,) float, seconds
    fit_window_s : float, seconds

    Returns
    -------
    (m, k) float, in the units of ``positions``
    """
    times, positions = np.asarray(times, float), np.asarray(positions, float)
    if (times.ndim != 1 or positions.ndim != 2 or len(times) != len(positions)
            or len(times) == 0):
        raise ValueError(f"times, positions: expected (n,) and (n, k), got {times.shape}, "
                         f"{positions.shape}")
    future_times = np.asarray(future_times, float)
    if future_times.ndim != 1:
        raise ValueError(f"future_times: expected (m,) seconds, got shape {future_times.shape}")
    sel = times >= times[-1] - fit_window_s
    if sel.sum() < 2:
        vel = np.zeros(positions.shape[1])
    else:
        t, p = times[sel], positions[sel]
        vel = (p[-1] - p[0]) / max(t[-1] - t[0], 1e-6)
    return positions[-1] + (future_times - times[-1])[:, None] * vel


def resample(times, values, new_times) -> np.ndarray:
    """Linear interpolation of values sampled at increasing times, clamped at the ends.

    Parameters
    ----------
    times : (n,) float, seconds, strictly increasing
    values : (n, k) float
    new_times : (m,) float, seconds

    Returns
    -------
    (m, k) float, in the units of ``values``
    """
    times, values = np.asarray(times, float), np.asarray(values, float)
    new_times = np.asarray(new_times, float)
    if times.ndim != 1 or values.ndim != 2 or len(values) != len(times) or len(times) == 0:
        raise ValueError(f"times, values: expected (n,) seconds and (n, k), got {times.shape}, "
                         f"{values.shape}")
    # np.interp reads decreasing or repeated times silently wrong
    if np.any(np.diff(times) <= 0):
        raise ValueError("times: expected strictly increasing seconds")
    if new_times.ndim != 1:
        raise ValueError(f"new_times: expected (m,) seconds, got shape {new_times.shape}")
    return np.stack([np.interp(new_times, times, values[:, j]) for j in range(values.shape[1])],
                    axis=1)
