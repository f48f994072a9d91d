"""Ranking the placements of one object in one area (thesis Sec. 7.3.1, Fig. 7.2).

Sample collision-free candidates from the clouds, compute their features,
score them with a learned linear model (one weight vector, or one per task
combined by voting) and return the best ``top_k``.

A :class:`PlacementModel` holds the learned weights in raw feature units and
is saved as ``.npz`` (``np.load(..., allow_pickle=False)``).
"""

import os
from dataclasses import dataclass

import numpy as np

from placing_node.candidates import CandidateSettings, sample_candidates
from placing_node.cloud_models import CloudModelSettings, CloudStabilityChecker, first_stable
from placing_node.clouds import PlacingInputError, check_cloud
from placing_node.features import FeatureSettings, placement_features
from placing_node.svm import vote
from placing_node.views import voxel_downsample


def shipped_model_path():
    """The model installed with the package (share/placing_node/models), or the source tree's."""
    try:
        from ament_index_python.packages import get_package_share_directory
        path = os.path.join(get_package_share_directory('placing_node'), 'models', 'placing_model.npz')
        if os.path.exists(path):
            return path
    except Exception:  # not installed: fall back to the source tree
        pass
    return os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'models',
                        'placing_model.npz')


class PlacementModel:
    """Linear placing scores ``X @ coef.T + intercept`` for r >= 1 tasks.

    Parameters
    ----------
    coef : (r, p) float, weights on raw features
    intercept : (r,) float
    tasks : sequence of r str, names of the tasks (object|area pairs)
    """

    def __init__(self, coef, intercept, tasks):
        # not an estimator: a container of learned weights, so it checks them on construction
        coef = np.atleast_2d(np.asarray(coef, dtype=float))
        intercept = np.atleast_1d(np.asarray(intercept, dtype=float))
        if coef.ndim != 2 or coef.shape[1] < 1:
            raise ValueError(f'coef: expected (r, p) float weights, got shape {coef.shape}')
        if not (np.all(np.isfinite(coef)) and np.all(np.isfinite(intercept))):
            raise ValueError('coef, intercept: contain NaN or infinite values')
        if intercept.shape != (coef.shape[0],):
            raise ValueError(f'intercept: expected ({coef.shape[0]},), got {intercept.shape}')
        if len(tasks) != coef.shape[0]:
            raise ValueError(f'tasks: expected {coef.shape[0]} names, got {len(tasks)}')
        self.coef = coef
        self.intercept = intercept
        self.tasks = [str(t) for t in tasks]

    @classmethod
    def from_estimator(cls, estimator, tasks=None):
        """Convert a fitted LinearSVM, IndependentSVMs or SharedSparsitySVM.

        The estimators learn on standardised features ``(x - mean) / scale``; the weights
        are folded back into raw feature units: ``theta / scale`` and
        ``b - (theta / scale) . mean``.

        Parameters
        ----------
        estimator : fitted :mod:`placing_node.svm` estimator
        tasks : sequence of str or None, task names (default: the estimator's ``tasks_``)

        Returns
        -------
        PlacementModel
        """
        if hasattr(estimator, 'models_'):
            parts = [cls.from_estimator(m) for m in estimator.models_]
            coef = np.concatenate([p.coef for p in parts])
            intercept = np.concatenate([p.intercept for p in parts])
            return cls(coef, intercept, tasks if tasks is not None else list(map(str, estimator.tasks_)))
        sc = estimator.scaler_
        theta = np.atleast_2d(estimator.coef_) / sc.scale_
        b = np.atleast_1d(estimator.intercept_) - theta @ sc.mean_
        names = tasks if tasks is not None else list(map(str, getattr(estimator, 'tasks_', ['joint'])))
        return cls(theta, b, names)

    def task_scores(self, X):
        """Per-task margins (n, r) of feature rows ``X`` (n, p)."""
        X = np.asarray(X, dtype=float)
        if X.ndim != 2 or X.shape[1] != self.coef.shape[1]:
            raise ValueError(f'X: expected (n, {self.coef.shape[1]}) features, got {X.shape}')
        if not np.all(np.isfinite(X)):
            raise ValueError('X: contains NaN or infinite values')
        return X @ self.coef.T + self.intercept

    def score(self, X):
        """Scores (n,) of feature rows ``X`` (n, p): the margin for one task, :func:`vote` for several."""
        s = self.task_scores(X)
        return s[:, 0] if s.shape[1] == 1 else vote(s)

    def task_model(self, name):
        """The single-task model of task ``name`` (an ``object|area`` pair), or None.

        A pair the model was trained on is ranked best by its own weights (the
        SESO scenario of Sec. 7.5.2, Table 7.3), a new pair by the vote of all
        tasks (NENO, Eq. 7.3 "different models vote").
        """
        if name not in self.tasks:
            return None
        i = self.tasks.index(name)
        return PlacementModel(self.coef[i:i + 1], self.intercept[i:i + 1], [name])

    def for_pair(self, object_class, area_class, known_pair=True):
        """The model to rank one object class in one area class with, and a note saying which.

        With ``known_pair`` and a task named ``object_class|area_class``,
        that task's own model (:meth:`task_model`); otherwise the whole model
        (the vote of all its tasks, or its single weight vector).

        Returns
        -------
        model : PlacementModel
        note : str
        """
        name = f'{object_class}|{area_class}'
        if len(self.tasks) == 1:
            return self, f'ranked by the single model {self.tasks[0]}'
        if name in self.tasks:
            if known_pair:
                return self.task_model(name), f'ranked by the task model {name} (a pair the model was trained on)'
            why = 'known_pair_model is off'
        else:
            why = f'{name} is not one of them'
        return self, f'ranked by the vote of {len(self.tasks)} task models ({why})'

    def save(self, path):
        """Write ``coef``, ``intercept`` and ``tasks`` to an ``.npz`` file (no pickles)."""
        np.savez(path, coef=self.coef, intercept=self.intercept, tasks=np.array(self.tasks))

    @classmethod
    def load(cls, path):
        """Read a model written by :meth:`save` (``allow_pickle=False``).

        Raises
        ------
        ValueError
            A file without the arrays ``coef``, ``intercept`` and ``tasks``, or with bad ones.
        """
        with np.load(path, allow_pickle=False) as f:
            missing = [k for k in ('coef', 'intercept', 'tasks') if k not in f.files]
            if missing:
                raise ValueError(f'{path}: not a placing model (no {", ".join(missing)} array)')
            return cls(f['coef'], f['intercept'], list(f['tasks']))


@dataclass(frozen=True)
class RankSettings:
    """Ranking settings: candidates sampled, input bounds (m, points), and the sub-settings.

    ``max_object_points`` bounds the object cloud: every sampled candidate
    moves all its points, so memory grows as ``n_candidates`` times its size
    (400,000 points took 19 s for 50 candidates).

    Attributes
    ----------
    n_candidates : int, candidates sampled per request
    reject_colliding : bool, drop candidates that start in collision (below)
    max_object_size, max_area_size : float, metres, largest extent of the object and area clouds
    max_object_points : int, largest object cloud
    max_area_points : int, largest area cloud after a 1 cm voxel grid
    candidates, features, collision_models : the sub-settings

    ``reject_colliding`` drops the sampled candidates whose start pose penetrates
    the area's collision model built from its cloud
    (:meth:`placing_node.cloud_models.CloudStabilityChecker.colliding`, a
    penetration query each, no simulation) before they are ranked: the thesis's
    candidates are collision-free (Sec. 7.5.1, 7.5.3), and the model learned
    from collision-free placements only, so it cannot rank colliding ones low.
    """

    n_candidates: int = 300
    reject_colliding: bool = False
    max_object_size: float = 1.5
    max_object_points: int = 20000
    max_area_size: float = 5.0
    max_area_points: int = 30000
    candidates: CandidateSettings = CandidateSettings()
    features: FeatureSettings = FeatureSettings()
    collision_models: CloudModelSettings = CloudModelSettings()


@dataclass(frozen=True)
class RankedPlacements:
    """The best placements, best first.

    Attributes
    ----------
    rotations : (k, 3, 3) float, object-to-area rotations
    translations : (k, 3) float, metres
    scores : (k,) float
    """

    rotations: np.ndarray
    translations: np.ndarray
    scores: np.ndarray


def check_placing_clouds(object_points, area_points, settings=RankSettings()):
    """The two clouds as float arrays, or PlacingInputError if they cannot be ranked.

    Empty, non-finite or degenerate clouds, and clouds beyond the size bounds
    of ``settings`` (which keep memory bounded) are refused.

    Returns
    -------
    object_points : (n_o, 3) float, area_points : (n_a, 3) float, metres
    """
    object_points = check_cloud(object_points, 'object_points')
    area_points = check_cloud(area_points, 'area_points')
    if len(object_points) > settings.max_object_points:
        raise PlacingInputError(f'object_points: {len(object_points)} points, more than the '
                                f'{settings.max_object_points} accepted: voxel-downsample the cloud '
                                f'(the training clouds are 5 mm voxel grids)')
    obj_size, area_size = np.ptp(object_points, axis=0).max(), np.ptp(area_points, axis=0).max()
    if obj_size > settings.max_object_size:
        raise PlacingInputError(f'object_points: {obj_size:.2f} m across, more than the '
                                f'{settings.max_object_size} m accepted')
    if area_size > settings.max_area_size:
        raise PlacingInputError(f'area_points: {area_size:.2f} m across, more than the '
                                f'{settings.max_area_size} m accepted: crop the cloud to the placing area')
    n_voxels = len(voxel_downsample(area_points, 0.01))
    if n_voxels > settings.max_area_points:
        raise PlacingInputError(f'area_points: {n_voxels} points after a 1 cm voxel grid, more than '
                                f'the {settings.max_area_points} accepted: crop the cloud to the placing area')
    return object_points, area_points


def rank_placements(object_points, area_points, model, top_k, rng, settings=RankSettings(), checker=None):
    """Rank sampled placements of an object cloud in an area cloud.

    Parameters
    ----------
    object_points : (n_o, 3) float, metres, object frame
    area_points : (n_a, 3) float, metres, area frame (z up)
    model : PlacementModel
    top_k : int >= 1
    rng : numpy.random.Generator (candidate sampling)
    settings : RankSettings
    checker : CloudStabilityChecker of these two clouds, optional
        Used for ``settings.reject_colliding``, so that a caller who also
        checks stability builds the collision models once; when None, one is
        built (with ``settings.collision_models``) and closed here.

    Returns
    -------
    RankedPlacements, at most ``top_k`` placements, best first

    Raises
    ------
    PlacingInputError
        Refused clouds (:func:`check_placing_clouds`), an object larger than
        its area, no supported (and, with ``reject_colliding``,
        collision-free) placement, or ``top_k`` not an int >= 1.
    TypeError
        ``rng`` not a ``numpy.random.Generator``.
    """
    if isinstance(top_k, bool) or not isinstance(top_k, (int, np.integer)) or top_k < 1:
        raise PlacingInputError(f'top_k: expected an int >= 1, got {top_k!r}')
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f'rng: expected a numpy.random.Generator, got {type(rng).__name__}')
    object_points, area_points = check_placing_clouds(object_points, area_points, settings)
    rot, trans = sample_candidates(object_points, area_points, settings.n_candidates, rng, settings.candidates)
    if settings.reject_colliding:
        if checker is None:
            with CloudStabilityChecker(object_points, area_points, settings.collision_models) as own:
                free = ~own.colliding(rot, trans)
        else:
            free = ~checker.colliding(rot, trans)
        if not free.any():
            raise PlacingInputError(f'every one of the {len(rot)} sampled placements starts inside the area '
                                    f'cloud: the object does not fit there')
        rot, trans = rot[free], trans[free]
    X = placement_features(object_points, area_points, rot, trans, settings.features)
    scores = model.score(X)
    order = np.argsort(-scores, kind='stable')[:top_k]
    return RankedPlacements(rot[order], trans[order], scores[order])


def rank_and_screen(object_points, area_points, model, n_ranked, rng, settings=RankSettings(),
                    top_k=None, max_checks=30):
    """Rank placements and, with ``top_k``, keep the first ``top_k`` that stay in simulation.

    One set of collision models is built from the two clouds (when
    ``settings.reject_colliding`` or the check needs it) and serves both the
    collision filter of :func:`rank_placements` and the stability pre-check
    (:func:`placing_node.cloud_models.first_stable`, Sec. 7.5.6).

    Parameters
    ----------
    object_points, area_points, model, rng, settings : as for :func:`rank_placements`
    n_ranked : int >= 1, placements ranked (the ``top_k`` of :func:`rank_placements`)
    top_k : int >= 1 or None, placements wanted from the check; None: no check
    max_checks : int >= 1, most placements simulated

    Returns
    -------
    ranked : RankedPlacements
    screened : ScreenedPlacements or None (no check)
    """
    if not (settings.reject_colliding or top_k):
        return rank_placements(object_points, area_points, model, n_ranked, rng, settings), None
    object_points, area_points = check_placing_clouds(object_points, area_points, settings)
    with CloudStabilityChecker(object_points, area_points, settings.collision_models) as checker:
        ranked = rank_placements(object_points, area_points, model, n_ranked, rng, settings, checker)
        if not top_k:
            return ranked, None
        return ranked, first_stable(checker, ranked.rotations, ranked.translations, top_k, max_checks)
