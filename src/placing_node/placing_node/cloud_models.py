"""Collision models built from perceived clouds, for a simulated stability check.

The thesis's robot experiment (Sec. 7.5.6, Table 7.3, "w/ obj models")
simulates each ranked placement before executing it and tries the next one
if the object moves.  A robot has only the clouds it sees, so here the
models of that test are built from the clouds (no mesh of the object or the
area is needed):

* **The object** becomes a dynamic rigid body: a compound of convex parts
  (``decomposition='parts'``, :func:`octree_parts`: the cloud's cells of
  ``object_cell`` metres are split into octants until their points are
  flat, down to ``object_min_cell``; each part is the hull of a cell's
  points and of those within ``object_margin`` of it, so that the parts
  overlap and leave no cracks), or the convex hull of all its points
  (``decomposition='hull'``).  The parts keep the hollows of concave
  objects (a mug's inside, a martini glass's bowl) that a single hull
  fills, and they are deterministic: the same cloud always gives the same
  parts.  Clouds or parts thinner than ``min_thickness`` (a disc seen from
  above) are thickened along their thinnest axis so that their hull has a
  volume.  Mass, centre of mass and inertia are those of the union of the
  parts with a uniform ``density`` (kg/m^3; overlaps are counted twice).
  The default of 500 kg/m^3 is a *bulk* density: the hull of a hollow dish
  encloses air, so a material density (2,400 kg/m^3 for ceramic) would
  make it several times too heavy.  For one rigid body on a static
  support, stability does not depend on the mass (gravity scales out); the
  centre of mass and the shape are what matter.
* **The area** becomes static geometry, from its cloud on a 5 mm voxel
  grid (``area_voxel``; at most ``max_area_voxels`` voxels): the convex
  parts of :func:`octree_parts` (``area_model='parts'``, cells of
  ``area_cell`` down to ``area_min_cell``: a rack's tines stay separate
  posts, a hook keeps its arm; with ``area_merge``, the default, whole flat
  neighbouring cells are then merged, :mod:`placing_node.flat_merge`, so
  that a smooth flat table top becomes a few slabs instead of one per 8 cm
  cell, while gaps, notches and posts stay as they were), or one cube of
  side ``area_box`` centred on each voxel's points (``area_model='cubes'``;
  7.5 mm on 5 mm closes the holes that sensor dropout leaves, but a large
  table makes tens of thousands of cubes, slow to build).  A height field
  would be cheaper but keeps only the top surface, so it cannot hold a
  hook's arm or the space under a rack's tines.  Both models stay within a
  few millimetres of the points, inside the candidates' 4 mm drop clearance
  (:mod:`placing_node.candidates`) plus the labeller's 3 mm penetration
  tolerance.

The defaults (object: one hull; area: octree parts) were chosen by their
agreement with the true-model labeller on a development seed (seed 1, 27
pairs x 100 placements: hull / parts 0.888, parts / parts 0.866, hull /
cubes 0.864, parts / cubes 0.857; the hull also had the fewest unstable
placements among those it called stable), and reported on another seed
(:mod:`placing_node.evaluation.cloud_check`, ``docs/results/placing.md``).
On these noisy, top-biased clouds the parts of a thin or partly seen
object (a candy cane or a mug lying on a table) misplace its centre of
mass more than its hull does.

The simulation itself is the labeller's (:mod:`placing_node.labeller`):
2 s at 240 Hz, stable if the object stays within 5 cm and 45 degrees.
"""

from dataclasses import dataclass

import numpy as np
import pybullet as pb
from scipy.spatial import ConvexHull, QhullError

from placing_node.catalog import ShapeModel
from placing_node.clouds import PlacingInputError, check_cloud, check_poses
from placing_node.flat_merge import FlatCell, merge_flat_cells
from placing_node.labeller import LabelSettings, StabilityLabeller
from placing_node.views import voxel_downsample


@dataclass(frozen=True)
class CloudModelSettings:
    """How clouds become collision models (metres, kg/m^3) and how they are simulated.

    Attributes
    ----------
    density : float, kg/m^3, bulk density of the object's parts
    decomposition : str, the object: ``'hull'`` (one convex hull, the default) or ``'parts'`` (:func:`octree_parts`)
    object_cell, object_min_cell, object_flatness, object_margin : float, metres,
        the object's :func:`octree_parts` (largest and smallest cells, flatness, overlap)
    area_model : str, the area: ``'parts'`` (:func:`octree_parts`, the default) or ``'cubes'`` (one per voxel)
    area_cell, area_min_cell, area_flatness, area_margin : float, metres, the area's :func:`octree_parts`
    area_merge : bool, merge whole flat neighbouring cells of the area's parts into larger flat parts
        (:mod:`placing_node.flat_merge`, its tests on the ``area_voxel`` lattice).  Default
        true: on the development seed (seed 1, 27 pairs x 100 placements) it left the 27 perceived
        areas' models as they were (same agreement, 0.888), and it makes a smooth 1 m table one
        slab instead of 169, which is what a check on it costs (docs/results/placing.md)
    area_merge_rise : float, metres, largest height by which a merged part may rise above (or sink
        below) the cells' parts it replaces: 1 mm, so that a merge simplifies the model without
        moving its surface (without the bound, on seed 1, the noisy clouds' merged tops rose and
        the agreement fell to 0.885)
    area_voxel, area_box : float, metres, grid and cube side of ``'cubes'``
    min_part_points : int, cells with fewer points make no part
    min_thickness : float, metres, thinner clouds or parts are thickened to it
    max_area_voxels : int, bound on the area's 5 mm voxels (memory and build time)
    labels : LabelSettings, the stability test (one placement at a time)
    """

    density: float = 500.0
    decomposition: str = 'hull'
    object_cell: float = 0.03
    object_min_cell: float = 0.0075
    object_flatness: float = 0.006
    object_margin: float = 0.004
    area_model: str = 'parts'
    area_cell: float = 0.08
    area_min_cell: float = 0.01
    area_flatness: float = 0.012
    area_margin: float = 0.006
    area_merge: bool = True
    area_merge_rise: float = 0.001
    area_voxel: float = 0.005
    area_box: float = 0.0075
    min_part_points: int = 6
    min_thickness: float = 0.004
    max_area_voxels: int = 40000
    labels: LabelSettings = LabelSettings(batch=1)


def _check_points(points, name, min_points):
    """``points`` as a finite float64 (n, 3) array with n >= ``min_points``, or PlacingInputError."""
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3 or len(points) < min_points:
        raise PlacingInputError(f'{name}: expected ({min_points} or more, 3) float metres, got shape '
                                f'{points.shape}')
    if not np.all(np.isfinite(points)):
        raise PlacingInputError(f'{name}: contains NaN or infinite coordinates')
    return points


def _thickened(points, min_thickness):
    """``points``, with offset copies along the thinnest axis if thinner than ``min_thickness``."""
    centred = points - points.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    normal = vt[2]
    depth = np.ptp(centred @ normal)
    if depth >= min_thickness:
        return points
    half = 0.5 * (min_thickness - depth)
    return np.concatenate([points + half * normal, points - half * normal])


def hull_vertices(points, min_thickness=0.004):
    """Vertices (m, 3), metres, of the convex hull of ``points`` (thickened if flat).

    Parameters
    ----------
    points : (n, 3) float, metres, n >= 1
    min_thickness : float, metres, clouds thinner than this are thickened to it

    Raises
    ------
    PlacingInputError
        Wrong shapes, NaN, or points that span no volume even after thickening (collinear or a
        single point).
    """
    points = _check_points(points, 'points', 1)
    pts = _thickened(points, min_thickness)
    try:
        hull = ConvexHull(pts)
    except QhullError as exc:
        raise PlacingInputError(f'points: no convex hull ({len(points)} points span no volume)') from exc
    return pts[hull.vertices]


def convex_mass_properties(vertices):
    """Volume, centroid and second moment of a solid convex polytope of unit density.

    The polytope is cut into tetrahedra from an interior point ``a``; for a
    tetrahedron ``(a, a + u, a + v, a + w)`` of signed volume ``D / 6``,
    ``D = u . (v x w)``, the second moment about ``a`` is
    ``D / 120 (u u^T + v v^T + w w^T + s s^T)`` with ``s = u + v + w``
    (Tonon, J. Math. Stat. 2005).

    Parameters
    ----------
    vertices : (m, 3) float, metres, the hull's vertices, m >= 4

    Returns
    -------
    volume : float, m^3
    centroid : (3,) float, metres
    second_moment : (3, 3) float, m^5, ``integral of (x - centroid)(x - centroid)^T dV``

    Raises
    ------
    PlacingInputError
        Wrong shapes, NaN, or vertices that span no volume.
    """
    vertices = _check_points(vertices, 'vertices', 4)
    try:
        hull = ConvexHull(vertices)
    except QhullError as exc:
        raise PlacingInputError(f'vertices: no convex hull ({len(vertices)} points span no volume)') from exc
    apex = vertices[hull.vertices].mean(axis=0)
    u, v, w = (vertices[hull.simplices[:, k]] - apex for k in range(3))
    det = np.abs(np.einsum('ij,ij->i', u, np.cross(v, w)))
    volume = det.sum() / 6.0
    centroid = apex + (det[:, None] * (u + v + w)).sum(axis=0) / (24.0 * volume)
    s = u + v + w
    moment = np.einsum('n,ni,nj->ij', det, u, u) + np.einsum('n,ni,nj->ij', det, v, v) \
        + np.einsum('n,ni,nj->ij', det, w, w) + np.einsum('n,ni,nj->ij', det, s, s)
    moment /= 120.0
    d = centroid - apex
    return volume, centroid, moment - volume * np.outer(d, d)


def octree_parts(points, max_cell, min_cell, flatness, margin, min_points, min_thickness, merge_resolution=None,
                 merge_rise=0.0):
    """Convex parts of a cloud by octree splitting: flat cells are one part, others split.

    The cloud is cut into cells of ``max_cell`` metres (a grid anchored at its
    minimum corner).  A cell whose points are flat -- within ``flatness``
    metres of a plane, a patch of a surface or a thin post -- becomes one part,
    the convex hull of its points and of those within ``margin`` of it (so
    that neighbouring parts overlap and leave no cracks); any other cell is
    split into its 8 octants, down to ``min_cell``, where the hull is taken
    whatever its shape.  A table top thus becomes a few large slabs and a
    rack's tines stay separate posts, while the hull of a tine and the floor
    it stands on, which would fill the space beside the tine, is avoided.
    With ``max_cell == min_cell`` this is a regular grid.  Cells with fewer
    than ``min_points`` of their own points make no part.  With
    ``merge_resolution``, whole flat top-level cells are then merged into
    larger flat parts (:func:`placing_node.flat_merge.merge_flat_cells`, with
    the same ``flatness``, gaps up to ``margin``, heights within
    ``merge_rise`` of the cells' parts and a lattice of ``merge_resolution``):
    a flat table becomes a few slabs instead of one per cell.  The result is deterministic.

    Parameters
    ----------
    points : (n, 3) float, metres, n >= 1
    max_cell, min_cell : float, metres, largest and smallest cell sides
    flatness : float, metres, largest thickness (extent along the cell's
        thinnest principal axis) of a cell kept whole
    margin : float, metres
    min_points : int
    min_thickness : float, metres, parts thinner than this are thickened to it
    merge_resolution : float or None, metres, lattice spacing of the merge's tests (None: no merge)
    merge_rise : float, metres, largest height by which a merged part may leave the cells' parts

    Returns
    -------
    list of (m, 3) float arrays, metres, hull vertices of each part
    """
    if not 0 <= margin < max_cell or not 0 < min_cell <= max_cell:
        raise ValueError(f'octree_parts: expected 0 <= margin < max_cell and 0 < min_cell <= max_cell, '
                         f'got {margin}, {max_cell}, {min_cell}')
    points = _check_points(points, 'points', 1)
    lo = points.min(axis=0)
    keys, inverse = np.unique(np.floor((points - lo) / max_cell).astype(np.int64), axis=0, return_inverse=True)
    inverse = inverse.ravel()
    order = np.argsort(inverse, kind='stable')
    bounds = np.searchsorted(inverse[order], np.arange(len(keys) + 1))
    in_cell = {tuple(k): order[bounds[i]:bounds[i + 1]] for i, k in enumerate(keys)}
    neighbours = np.array([[x, y, z] for x in (-1, 0, 1) for y in (-1, 0, 1) for z in (-1, 0, 1)])
    none = np.zeros(0, dtype=np.int64)

    def within(idx, c_lo, size):
        """The indices ``idx`` of the points within ``margin`` of the cell (in cloud order)."""
        p = points[idx]
        return idx[np.all((p >= c_lo - margin) & (p <= c_lo + size + margin), axis=1)]

    # a cell is (lower corner, side, indices of the points within margin of it, top-level key or
    # None); margin < max_cell: those points lie in the 27 top-level cells around it, so no cell
    # scans the whole cloud
    cells = []
    for k in keys[::-1]:
        idx = np.sort(np.concatenate([in_cell.get(tuple(k + o), none) for o in neighbours]))
        cells.append((lo + k * max_cell, max_cell, within(idx, lo + k * max_cell, max_cell), tuple(k.tolist())))
    octants = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    parts, whole, split = [], {}, set()
    while cells:
        c_lo, size, near, key = cells.pop()
        members = points[near]
        inside = np.all((members >= c_lo) & (members < c_lo + size), axis=1)
        own = members[inside]
        if len(own) < min_points:
            continue
        centred = own - own.mean(axis=0)
        thin_axis = np.linalg.svd(centred, full_matrices=False)[2][-1]
        flat = np.ptp(centred @ thin_axis) <= flatness
        if key is not None and not flat:
            split.add(key)  # split, or kept whole at min_cell: the merge leaves its block alone
        if not flat and size / 2 >= min_cell * (1 - 1e-9):
            cells.extend((c_lo + o * size / 2, size / 2, within(near, c_lo + o * size / 2, size / 2), None)
                         for o in octants[::-1])
            continue
        try:
            parts.append(hull_vertices(members, min_thickness))
        except PlacingInputError:
            continue  # a cell of collinear points: its neighbours cover it
        if key is not None and flat:
            whole[key] = (len(parts) - 1, FlatCell(key, near[inside], parts[-1]))
    if merge_resolution is None or len(whole) < 2:
        return parts
    groups = merge_flat_cells(points, [c for _, c in whole.values()], split, flatness, margin, merge_rise,
                              merge_resolution)
    merged, dropped = {}, set()  # a group's part replaces that of its first cell; its other cells' go
    for g in groups:
        if len(g.keys) > 1:
            first, *rest = sorted(whole[k][0] for k in g.keys)
            merged[first] = g.vertices
            dropped.update(rest)
    return [merged.get(i, p) for i, p in enumerate(parts) if i not in dropped]


@dataclass(frozen=True)
class CloudObjectModel:
    """A dynamic model of an object built from its cloud.

    The body frame is the principal frame of inertia: ``o = axes @ b + com``
    takes a body-frame point ``b`` to the cloud's frame.

    Attributes
    ----------
    shape : catalog.ShapeModel, parts in the body frame, mass in kg
    com : (3,) float, metres, centre of mass in the cloud's frame
    axes : (3, 3) float, principal axes (columns) in the cloud's frame, det +1
    inertia : (3,) float, kg m^2, principal moments of inertia
    volume : float, m^3, summed volume of the parts
    """

    shape: ShapeModel
    com: np.ndarray
    axes: np.ndarray
    inertia: np.ndarray
    volume: float

    def body_poses(self, rotations, translations):
        """Body poses of placements given in the cloud's frame.

        A placement takes a cloud-frame point ``o`` to ``R o + t``; the body
        then has rotation ``R axes`` and position ``R com + t``.

        Parameters
        ----------
        rotations : (n, 3, 3) float
        translations : (n, 3) float, metres

        Returns
        -------
        rotations : (n, 3, 3) float, translations : (n, 3) float, metres
        """
        rotations = np.asarray(rotations, dtype=float)
        return rotations @ self.axes, np.asarray(translations, dtype=float) + rotations @ self.com


def object_model_from_cloud(points, settings=CloudModelSettings(), name='cloud_object'):
    """Build a dynamic collision model of an object from its cloud.

    Parameters
    ----------
    points : (n, 3) float, metres, the object's cloud in any frame
    settings : CloudModelSettings
    name : str, name of the PyBullet shape

    Returns
    -------
    CloudObjectModel

    Raises
    ------
    PlacingInputError
        Degenerate or non-finite clouds (see :func:`placing_node.clouds.check_cloud`).
    """
    points = check_cloud(points, 'object_points')
    if settings.density <= 0:
        raise ValueError(f'density: expected > 0 kg/m^3, got {settings.density}')
    if settings.decomposition == 'parts':
        parts = octree_parts(points, settings.object_cell, settings.object_min_cell, settings.object_flatness,
                             settings.object_margin, settings.min_part_points, settings.min_thickness)
        if not parts:  # too few points per cell: the whole cloud is one part
            parts = [hull_vertices(points, settings.min_thickness)]
    elif settings.decomposition == 'hull':
        parts = [hull_vertices(points, settings.min_thickness)]
    else:
        raise ValueError(f"decomposition: expected 'parts' or 'hull', got {settings.decomposition!r}")
    props = [convex_mass_properties(p) for p in parts]
    volumes = np.array([v for v, _, _ in props])
    volume = volumes.sum()
    com = (volumes[:, None] * np.array([c for _, c, _ in props])).sum(axis=0) / volume
    # parallel-axis theorem: each part's second moment about the common centre of mass
    moment = sum(m + v * np.outer(c - com, c - com) for v, c, m in props)
    mass = settings.density * volume
    inertia_tensor = settings.density * (np.trace(moment) * np.eye(3) - moment)
    eigvals, axes = np.linalg.eigh(inertia_tensor)
    if np.linalg.det(axes) < 0:
        axes[:, 2] *= -1
    body_parts = tuple((p - com) @ axes for p in parts)
    return CloudObjectModel(ShapeModel(name, body_parts, float(mass)), com, axes, eigvals, float(volume))


def area_model_from_cloud(points, settings=CloudModelSettings(), name='cloud_area'):
    """Build a static collision model of a placing area from its cloud.

    Parameters
    ----------
    points : (n, 3) float, metres, the area's cloud in the frame of the placements
    settings : CloudModelSettings (``area_*``, ``max_area_voxels``)
    name : str, name of the PyBullet shape

    Returns
    -------
    catalog.ShapeModel, mass 0: the convex parts of :func:`octree_parts`
    (``area_model='parts'``), or one (8, 3) cube per occupied voxel (``'cubes'``)

    Raises
    ------
    PlacingInputError
        Non-finite or degenerate clouds, or more than ``max_area_voxels`` voxels of 5 mm.
    """
    points = check_cloud(points, 'area_points')
    if settings.area_voxel <= 0 or settings.area_box <= 0:
        raise ValueError(f'area_voxel, area_box: expected > 0 metres, got {settings.area_voxel}, '
                         f'{settings.area_box}')
    centres = voxel_downsample(points, settings.area_voxel)
    if len(centres) > settings.max_area_voxels:
        raise PlacingInputError(f'area_points: {len(centres)} voxels of {settings.area_voxel} m, more than '
                                f'the {settings.max_area_voxels} accepted: crop the cloud to the placing area')
    if settings.area_model == 'parts':
        parts = octree_parts(centres, settings.area_cell, settings.area_min_cell, settings.area_flatness,
                             settings.area_margin, settings.min_part_points, settings.min_thickness,
                             merge_resolution=settings.area_voxel if settings.area_merge else None,
                             merge_rise=settings.area_merge_rise)
        if not parts:
            raise PlacingInputError('area_points: too sparse for a collision model (no cell holds '
                                    f'{settings.min_part_points} points)')
        return ShapeModel(name, tuple(parts), 0.0)
    if settings.area_model != 'cubes':
        raise ValueError(f"area_model: expected 'parts' or 'cubes', got {settings.area_model!r}")
    corners = 0.5 * settings.area_box * np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1)
                                                  for z in (-1, 1)], dtype=float)
    return ShapeModel(name, tuple(centres[:, None, :] + corners[None]), 0.0)


class CloudStabilityChecker:
    """Simulate placements of an object cloud on an area cloud, one at a time.

    Builds the models of :func:`object_model_from_cloud` and
    :func:`area_model_from_cloud` in a PyBullet DIRECT world of its own (a
    :class:`~placing_node.labeller.StabilityLabeller`) and gives the object
    body its computed inertia.

    Parameters
    ----------
    object_points : (n_o, 3) float, metres, the object's cloud (frame of the placements' rotations)
    area_points : (n_a, 3) float, metres, the area's cloud (frame of the placements)
    settings : CloudModelSettings
    """

    def __init__(self, object_points, area_points, settings=CloudModelSettings()):
        self.settings = settings
        self.object_model = object_model_from_cloud(object_points, settings)
        self.area_model = area_model_from_cloud(area_points, settings)
        self._labeller = StabilityLabeller(self.object_model.shape, self.area_model, settings.labels)
        world = self._labeller.world
        for body in self._labeller.objects:
            pb.changeDynamics(body, -1, localInertiaDiagonal=self.object_model.inertia.tolist(),
                              physicsClientId=world.client)

    def close(self):
        """Disconnect the checker's PyBullet world."""
        self._labeller.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def colliding(self, rotations, translations):
        """Whether each placement (clouds' frames) starts inside the area model, (n,) bool; no simulation.

        ``rotations`` (n, 3, 3) and ``translations`` (n, 3) metres are checked by
        :func:`placing_node.clouds.check_poses` (PlacingInputError).
        """
        rotations, translations = check_poses(rotations, translations)
        return self._labeller.colliding(*self.object_model.body_poses(rotations, translations))

    def check(self, rotations, translations):
        """Simulate placements given in the clouds' frames.

        Parameters
        ----------
        rotations : (n, 3, 3) float
        translations : (n, 3) float, metres

        Returns
        -------
        stable : (n,) bool, stayed within the labeller's bounds for its duration
        colliding : (n,) bool, the start pose penetrates the area model (not simulated)

        Raises
        ------
        PlacingInputError
            Placements refused by :func:`placing_node.clouds.check_poses`.
        """
        rotations, translations = check_poses(rotations, translations)
        rot, trans = self.object_model.body_poses(rotations, translations)
        stable, colliding, _ = self._labeller.label(rot, trans)
        return stable, colliding


@dataclass(frozen=True)
class ScreenedPlacements:
    """The outcome of :func:`first_stable`.

    Attributes
    ----------
    passed : (m,) int, indices of the placements that stayed, in rank order (m <= top_k)
    examined : int, how many ranked placements were looked at (the first ``examined``)
    checked : int, how many of those were simulated
    colliding : int, how many of those started in collision with the area model (not simulated)
    """

    passed: np.ndarray
    examined: int
    checked: int
    colliding: int


def first_stable(checker, rotations, translations, top_k, max_checks):
    """Check ranked placements in order; keep the first ``top_k`` that stay.

    This is the stability pre-check of the thesis's robot experiment
    (Sec. 7.5.6: "if the check fails, try the next placement"), bounded by
    ``max_checks`` simulations.  A placement whose start pose penetrates the
    area model is skipped without simulation (a penetration query, well under
    a millisecond) and does not count against ``max_checks``: the data set the
    ranking model learned from holds collision-free placements only
    (Sec. 7.5.1), so the model has never learned to rank colliding ones low.

    Parameters
    ----------
    checker : CloudStabilityChecker (or anything with its ``check``)
    rotations : (n, 3, 3) float, best first
    translations : (n, 3) float, metres
    top_k : int >= 1
    max_checks : int >= 1, most placements simulated

    Returns
    -------
    ScreenedPlacements
    """
    if top_k < 1 or max_checks < 1:
        raise ValueError(f'top_k, max_checks: expected >= 1, got {top_k}, {max_checks}')
    if len(rotations) != len(translations):
        raise ValueError(f'rotations, translations: expected the same number of placements, got '
                         f'{len(rotations)} and {len(translations)}')
    passed, n_colliding, checked, examined = [], 0, 0, 0
    for i in range(len(rotations)):
        if checked == max_checks or len(passed) == top_k:
            break
        stable, colliding = checker.check(rotations[i:i + 1], translations[i:i + 1])
        examined += 1
        if colliding[0]:
            n_colliding += 1
            continue
        checked += 1
        if stable[0]:
            passed.append(i)
    return ScreenedPlacements(np.array(passed, dtype=int), examined, checked, n_colliding)
