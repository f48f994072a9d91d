"""Physics-based priors on hallucinated humans (Sec. 3.3.3) and the base distribution B_h.

B_h (Alg. 1-2, Step 1) is "a uniform distribution over all possible human
configurations in the scene".  We make it concrete as a finite, physically
valid set: every pose type at every grid location and yaw bin that passes

* kinematics: no point of the skeleton (joints and points along its bones)
  lies inside a scene part (an occupancy grid of the boxes, shrunk by a small
  margin) or outside the room;
* dynamics: a standing pose has its feet on the floor; a sitting pose has its
  pelvis over a seat part whose top is within ``seat_tolerance`` of the pose's
  seat height, and is lifted to sit exactly on it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ArrangementError
from .poses import KIND_SITTING, KIND_STANDING, bone_points, place_poses
from .scene_data import FLOOR_LABEL, SEAT_LABELS, Room
from .skeleton import JOINT


def points_in_boxes(points, centers, sizes, yaws, margin=0.0):
    """Which points lie inside which oriented boxes.

    Parameters
    ----------
    points : (n, 3) float64, metres
    centers, sizes : (p, 3) float64, metres
    yaws : (p,) float64, radians
    margin : float, metres
        Each box is shrunk by this much on every face.

    Returns
    -------
    (n, p) bool
    """
    rel = points[:, None, :] - centers[None, :, :]
    c, s = np.cos(yaws), np.sin(yaws)
    lx = c * rel[..., 0] + s * rel[..., 1]
    ly = -s * rel[..., 0] + c * rel[..., 1]
    half = 0.5 * sizes - margin
    return ((np.abs(lx) <= half[:, 0]) & (np.abs(ly) <= half[:, 1])
            & (np.abs(rel[..., 2]) <= half[:, 2]))


class OccupancyGrid:
    """Voxel occupancy of a room's obstacles (every part but the floor).

    Parameters
    ----------
    room : Room
    resolution : float, metres
    margin : float, metres
        Boxes are shrunk by this much, so that touching is not colliding.
    """

    def __init__(self, room, resolution=0.05, margin=0.03):
        if not isinstance(room, Room):
            raise TypeError(f'room: expected Room, got {type(room).__name__}')
        if not resolution > 0:
            raise ValueError(f'resolution: expected a positive voxel size in metres, '
                             f'got {resolution}')
        self.room = room
        self.resolution = float(resolution)
        self.origin = np.array([room.extent[0, 0], room.extent[0, 1], 0.0])
        size = np.array([*(room.extent[1] - room.extent[0]), room.height])
        self.shape = np.maximum(np.ceil(size / resolution).astype(int), 1)
        self.grid = np.zeros(self.shape, dtype=bool)
        parts = room.parts
        for i in np.flatnonzero(~parts.mask({FLOOR_LABEL})):
            self._fill_box(parts.centers[i], parts.sizes[i], parts.yaws[i], margin)
        self._mark_outside_outline()

    def _fill_box(self, center, size, yaw, margin):
        c, s = abs(np.cos(yaw)), abs(np.sin(yaw))
        half = np.array([0.5 * (c * size[0] + s * size[1]), 0.5 * (s * size[0] + c * size[1]),
                         0.5 * size[2]])
        half = half + self.resolution
        lo = np.clip(np.floor((center - half - self.origin) / self.resolution).astype(int),
                     0, self.shape)
        hi = np.clip(np.ceil((center + half - self.origin) / self.resolution).astype(int),
                     0, self.shape)
        if np.any(hi <= lo):
            return
        axes = [self.origin[a] + (np.arange(lo[a], hi[a]) + 0.5) * self.resolution
                for a in range(3)]
        pts = np.stack(np.meshgrid(*axes, indexing='ij'), -1).reshape(-1, 3)
        # shrink by the margin, but keep at least two voxels, so that thin slabs (table tops)
        # stay solid and cannot fall between the points sampled along a bone
        shrunk = np.maximum(size - 2 * margin, 2 * self.resolution)
        inside = points_in_boxes(pts, center[None], shrunk[None], np.array([yaw]))[:, 0]
        block = self.grid[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]]
        block |= inside.reshape(block.shape)

    def occupied(self, points):
        """Bool array of ``points.shape[:-1]``: inside an obstacle or outside the room.

        Parameters
        ----------
        points : (..., 3) float64, metres
        """
        points = np.asarray(points, dtype=np.float64)
        idx = np.floor((points - self.origin) / self.resolution).astype(np.int64)
        outside = np.any((idx < 0) | (idx >= self.shape), axis=-1)
        idx = np.clip(idx, 0, self.shape - 1)
        return outside | self.grid[idx[..., 0], idx[..., 1], idx[..., 2]]

    def _mark_outside_outline(self):
        xs = self.origin[0] + (np.arange(self.shape[0]) + 0.5) * self.resolution
        ys = self.origin[1] + (np.arange(self.shape[1]) + 0.5) * self.resolution
        xy = np.stack(np.meshgrid(xs, ys, indexing='ij'), -1)
        self.grid[~self.room.contains(xy)] = True


@dataclass(frozen=True)
class HumanCandidates:
    """A finite set of human configurations h (Sec. 3.1), e.g. the support of B_h.

    Attributes
    ----------
    pose_type : (k,) int64
    xy : (k, 2) float64, metres, pelvis location
    yaw : (k,) float64, radians, facing direction
    z_offset : (k,) float64, metres, vertical shift (sitting poses sit on their seat)
    reference : (k, 3) float64, metres, world position of the torso joint
    log_prior : (k,) float64
        log B_h(h).  B_h is uniform over the pose types that fit somewhere in the
        room, then uniform over the valid locations and yaws of the chosen type:
        h = (type, location, orientation) with independent uniform priors.
    """

    pose_type: np.ndarray
    xy: np.ndarray
    yaw: np.ndarray
    z_offset: np.ndarray
    reference: np.ndarray
    log_prior: np.ndarray = None

    def __post_init__(self):
        if self.log_prior is None:
            types, inverse, counts = np.unique(self.pose_type, return_inverse=True,
                                               return_counts=True)
            object.__setattr__(self, 'log_prior',
                               -np.log(max(len(types), 1)) - np.log(counts[inverse]))
        cdf = np.cumsum(np.exp(self.log_prior - np.max(self.log_prior, initial=0.0)))
        object.__setattr__(self, '_cdf', cdf)

    def __len__(self):
        return int(self.pose_type.shape[0])

    def subset(self, idx):
        """Candidates ``idx``; the prior is renormalised over the subset's types."""
        return HumanCandidates(self.pose_type[idx], self.xy[idx], self.yaw[idx],
                               self.z_offset[idx], self.reference[idx])

    def sample_prior(self, rng, size):
        """(size,) int64: indices drawn from B_h."""
        u = rng.random(size) * self._cdf[-1]
        return np.minimum(np.searchsorted(self._cdf, u, side='right'), len(self) - 1)

    def joints(self, library):
        """(k, 15, 3) float64, metres: world joints of every candidate."""
        out = place_poses(library, self.pose_type, self.xy, self.yaw)
        out[..., 2] += self.z_offset[:, None]
        return out


def _grid(lo, hi, spacing):
    xs = np.arange(lo[0] + 0.5 * spacing, hi[0], spacing)
    ys = np.arange(lo[1] + 0.5 * spacing, hi[1], spacing)
    return np.stack(np.meshgrid(xs, ys, indexing='ij'), -1).reshape(-1, 2)


def _make(library, pose_type, xy, yaw, z_offset):
    ref = library.reference[pose_type].copy()
    c, s = np.cos(yaw), np.sin(yaw)
    world = np.empty((len(pose_type), 3))
    world[:, 0] = xy[:, 0] + c * ref[:, 0] - s * ref[:, 1]
    world[:, 1] = xy[:, 1] + s * ref[:, 0] + c * ref[:, 1]
    world[:, 2] = ref[:, 2] + z_offset
    return HumanCandidates(pose_type, xy, yaw, z_offset, world)


def collision_free(library, candidates, grid, per_bone=6):
    """(k,) bool: kinematic feasibility (Sec. 3.3.3) of every candidate."""
    if len(candidates) == 0:
        return np.zeros(0, dtype=bool)
    free = np.empty(len(candidates), dtype=bool)
    for start in range(0, len(candidates), 4096):
        part = candidates.subset(slice(start, start + 4096))
        pts = bone_points(part.joints(library), per_bone=per_bone)
        free[start:start + 4096] = ~grid.occupied(pts).any(axis=1)
    return free


def human_candidates(room, library, spacing=0.25, n_yaw=8, seat_spacing=0.1,
                     seat_tolerance=0.12, grid=None):
    """Enumerate the physically valid human configurations of a room (B_h's support).

    Parameters
    ----------
    room : Room
    library : PoseLibrary
    spacing : float, metres
        Grid step of standing locations on the floor.
    n_yaw : int
        Number of facing directions, evenly spaced in [0, 2 pi).
    seat_spacing : float, metres
        Grid step of sitting locations on each seat.
    seat_tolerance : float, metres
        Largest allowed difference between a seat's height and a pose's seat height.
    grid : OccupancyGrid, optional
        Reused if given.

    Returns
    -------
    HumanCandidates

    Raises
    ------
    ArrangementError
        If no configuration is valid (e.g. a room too small for a person).
    """
    if not spacing > 0 or not seat_spacing > 0:
        raise ValueError(f'spacing, seat_spacing: expected positive metres, '
                         f'got {spacing}, {seat_spacing}')
    if not isinstance(n_yaw, (int, np.integer)) or n_yaw < 1:
        raise ValueError(f'n_yaw: expected a positive int, got {n_yaw!r}')
    grid = OccupancyGrid(room) if grid is None else grid
    yaws = 2.0 * np.pi * np.arange(n_yaw) / n_yaw
    chunks = []
    standing = np.flatnonzero(library.kind == KIND_STANDING)
    floor_xy = _grid(room.extent[0], room.extent[1], spacing)
    floor_xy = floor_xy[room.contains(floor_xy)]
    if standing.size and floor_xy.size:
        t, p, y = np.meshgrid(standing, np.arange(len(floor_xy)), yaws, indexing='ij')
        cand = _make(library, t.ravel(), floor_xy[p.ravel()], y.ravel(), np.zeros(t.size))
        feet = cand.joints(library)[:, [JOINT['left_foot'], JOINT['right_foot']], :2]
        on_floor = np.all(room.contains(feet), axis=1)
        chunks.append(cand.subset(on_floor))
    sitting = np.flatnonzero(library.kind == KIND_SITTING)
    parts = room.parts
    for i in np.flatnonzero(parts.mask(SEAT_LABELS)):
        top = parts.top_heights()[i]
        for t in sitting:
            lift = top - library.seat_height[t]
            if abs(lift) > seat_tolerance:
                continue
            half = 0.5 * parts.sizes[i, :2]
            local = _grid(-half + 0.5 * min(seat_spacing, half.min()), half, seat_spacing)
            if local.size == 0:
                local = np.zeros((1, 2))
            c, s = np.cos(parts.yaws[i]), np.sin(parts.yaws[i])
            xy = parts.centers[i, :2] + local @ np.array([[c, s], [-s, c]])
            p, y = np.meshgrid(np.arange(len(xy)), yaws, indexing='ij')
            chunks.append(_make(library, np.full(p.size, t), xy[p.ravel()], y.ravel(),
                                np.full(p.size, lift)))
    if not chunks:
        raise ArrangementError(f'room {room.name!r}: no location for any human pose')
    fields = ('pose_type', 'xy', 'yaw', 'z_offset', 'reference')
    cand = HumanCandidates(*[np.concatenate([getattr(c, f) for c in chunks]) for f in fields])
    cand = cand.subset(collision_free(library, cand, grid))
    if len(cand) == 0:
        raise ArrangementError(f'room {room.name!r}: no collision-free, supported human pose '
                               f'(room too small or too cluttered)')
    return cand
