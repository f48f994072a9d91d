"""Candidate placements y = (location, orientation) of an object in a room (Sec. 4.2.3).

Locations are a grid on the top faces of the room's support surfaces (the floor
and every part labelled as a support, see :data:`scene_data.SUPPORT_LABELS`),
kept only where the space just above is free; orientations are ``n_yaw`` evenly
spaced bins.  Every potential of Eq. 4.10 factors into a location part and an
orientation part (Eq. 3.3 uses only the location, Eq. 3.4 only the yaw), so the
two are sampled from their own conditionals.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ArrangementError
from .physics import OccupancyGrid
from .scene_data import FLOOR_LABEL, SUPPORT_LABELS


@dataclass(frozen=True)
class PlacementCandidates:
    """Locations objects may be placed at.

    Attributes
    ----------
    positions : (c, 3) float64, metres
    surface : (c,) int64
        Index of the supporting part, or -1 for the floor.
    yaws : (b,) float64, radians
        Orientation bins.
    """

    positions: np.ndarray
    surface: np.ndarray
    yaws: np.ndarray

    def __len__(self):
        return int(self.positions.shape[0])

    def nearest(self, points):
        """(n,) int64: index of the candidate nearest to each of ``points`` (n, 3)."""
        points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        d2 = ((points[:, None, :] - self.positions[None]) ** 2).sum(-1)
        return np.argmin(d2, axis=1)

    def nearest_yaw(self, yaws):
        """(n,) int64: index of the orientation bin nearest to each yaw (radians)."""
        diff = np.angle(np.exp(1j * (np.asarray(yaws)[:, None] - self.yaws[None])))
        return np.argmin(np.abs(diff), axis=1)


def _surface_grid(center, size, yaw, spacing, inset):
    half = 0.5 * size[:2] - inset
    if np.any(half <= 0):
        return np.zeros((0, 2))  # too narrow to hold an object (e.g. a shelf's side panel)
    nx = max(int(np.floor(2 * half[0] / spacing)) + 1, 1)
    ny = max(int(np.floor(2 * half[1] / spacing)) + 1, 1)
    xs = np.linspace(-half[0], half[0], nx) if nx > 1 else np.zeros(1)
    ys = np.linspace(-half[1], half[1], ny) if ny > 1 else np.zeros(1)
    local = np.stack(np.meshgrid(xs, ys, indexing='ij'), -1).reshape(-1, 2)
    c, s = np.cos(yaw), np.sin(yaw)
    return center[:2] + local @ np.array([[c, s], [-s, c]])


def placement_candidates(room, spacing=0.1, n_yaw=16, inset=0.05, clearance=0.06, grid=None):
    """Enumerate candidate placements on every support surface of ``room``.

    Parameters
    ----------
    room : Room
    spacing : float, metres
        Grid step on each surface.
    n_yaw : int
        Number of orientation bins in [0, 2 pi).
    inset : float, metres
        Distance kept from the edge of each surface.
    clearance : float, metres
        Height above the surface that must be free.
    grid : OccupancyGrid, optional

    Returns
    -------
    PlacementCandidates

    Raises
    ------
    ArrangementError
        If the room has no free support surface.
    """
    if not spacing > 0:
        raise ValueError(f'spacing: expected positive metres, got {spacing}')
    if not isinstance(n_yaw, (int, np.integer)) or n_yaw < 1:
        raise ValueError(f'n_yaw: expected a positive int, got {n_yaw!r}')
    grid = OccupancyGrid(room) if grid is None else grid
    lo, hi = room.extent[0] + inset, room.extent[1] - inset
    xs = np.arange(lo[0], hi[0] + 1e-9, spacing)
    ys = np.arange(lo[1], hi[1] + 1e-9, spacing)
    floor = np.stack(np.meshgrid(xs, ys, indexing='ij'), -1).reshape(-1, 2)
    floor = floor[room.contains(floor)]
    positions = [np.column_stack([floor, np.zeros(len(floor))])]
    surface = [np.full(len(floor), -1)]
    parts = room.parts
    tops = parts.top_heights()
    support = parts.mask(SUPPORT_LABELS - {FLOOR_LABEL})
    for i in np.flatnonzero(support):
        xy = _surface_grid(parts.centers[i], parts.sizes[i], parts.yaws[i], spacing, inset)
        positions.append(np.column_stack([xy, np.full(len(xy), tops[i])]))
        surface.append(np.full(len(xy), i))
    positions = np.concatenate(positions)
    surface = np.concatenate(surface)
    above = positions + np.array([0.0, 0.0, clearance])
    free = ~grid.occupied(above)
    if not free.any():
        raise ArrangementError(f'room {room.name!r}: no free support surface to place objects on')
    return PlacementCandidates(positions[free], surface[free].astype(np.int64),
                               2.0 * np.pi * np.arange(n_yaw) / n_yaw)
