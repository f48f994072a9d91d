"""Hand-trajectory anticipation by sampling futures and scoring them (Sec. 6.2.4, Table 6.1).

For an observed history, candidate futures are sampled from the motion library (hand targets
and torso motion of training windows whose recent hand motion resembles the observation, drawn
with probability ``exp(-d^2 / 2 s_d^2)``). For each candidate the poses at keyframes are
generated toward its hand targets and scored by the human part of the GP-LCRF likelihood:

* ``"gplvm"`` (GP-LCRF): poses from Eq. 6.9 (L-BFGS; over configurations with the observed
  person's bone lengths, ``keep_bones``), scored by ``L(x, h)`` of Eq. 6.4 and the Gaussian
  latent transition of Eq. 6.6 (``x_0 = g(h)`` of the last observed pose);
* ``"ppca"`` (PPCA-LCRF): the same with the linear PPCA mapping;
* ``"highdim"`` (HighDim-LCRF): IK poses, a Gaussian on the distance to the nearest training
  pose and a Gaussian transition in the 42-D space (Sec. 6.3, baseline 4);
* ``"none"`` (ATCRF-like): IK poses, no human model (only the sampling prior ranks candidates).

The score is ``log prior + w * human score``; ``w`` is chosen on the training sequences
(leave-one-subject-out matching inside the training set, never on test data). The normalised
scores of the candidates are the distribution over futures; the top one is the MAP anticipation.
The transition scale of Eq. 6.6 is estimated from the training data (the thesis writes
``N(.; 0, 1)``; unit variance is meaningless once the latent scale is learned).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .checks import check_int, check_weight
from .gplvm import GPLVM
from .motion_library import RATE_HZ, MotionLibrary, history_descriptor
from .pose_synthesis import bone_lengths, ik_pose, synthesize_poses
from .ppca import PPCA
from .skeleton import D_POSE, RIGHT_HAND_SLICE
from .trajectory import modified_hausdorff

__all__ = ["HUMAN_MODELS", "HandFuture", "HandTrajectoryAnticipator", "NearestNeighbourFuture",
           "softmax"]

HUMAN_MODELS = ("none", "highdim", "ppca", "gplvm")
_WEIGHT_GRID = (0.0, 0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0)


def softmax(scores) -> np.ndarray:
    """Normalised ``exp(scores)`` of log-scores (n,), n >= 1; sums to 1.

    A score of -inf gets probability 0 (uniform if every score is -inf); NaN and +inf are
    refused: counted as -inf they would silently drop the best candidate.
    """
    s = np.asarray(scores, dtype=np.float64)
    if s.size == 0:
        raise ValueError("scores: expected at least one score")
    if np.any(np.isnan(s) | (s == np.inf)):
        raise ValueError("scores: contains NaN or +inf")
    finite = np.isfinite(s)
    if not finite.any():
        return np.full(s.shape, 1.0 / s.size)
    e = np.where(finite, np.exp(s - s[finite].max()), 0.0)
    return e / e.sum()


@dataclass(frozen=True)
class HandFuture:
    """One anticipated future.

    Attributes
    ----------
    probability : float
    times : (m,) float, seconds after the last observation
    hand : (m, 3) float, metres, world right-hand trajectory
    key_times : (K,) float, seconds
    key_poses : (K, 42) float, metres, torso-relative anticipated configurations
    key_roots : (K, 3) float, metres, anticipated torso positions
    action_now, action_next : int
        Action label (UTKinect ``ACTIONS`` index, -1 unlabelled) of the sampled training motion
        where it starts and half-way through its future.
    """

    probability: float
    times: np.ndarray
    hand: np.ndarray
    key_times: np.ndarray
    key_poses: np.ndarray
    key_roots: np.ndarray
    action_now: int = -1
    action_next: int = -1


def _check_horizon(horizon_s, longest_s):
    """``horizon_s`` (None: ``longest_s``) as a float in (0, longest_s] seconds, or ValueError."""
    horizon_s = longest_s if horizon_s is None else float(horizon_s)
    if not 0 < horizon_s <= longest_s + 1e-9:
        raise ValueError(f"horizon_s: expected (0, {longest_s}] seconds, got {horizon_s}")
    return horizon_s


def _check_history(poses, roots, n_hist):
    poses = np.asarray(poses, dtype=np.float64)
    roots = np.asarray(roots, dtype=np.float64)
    if poses.ndim != 2 or poses.shape[1] != D_POSE:
        raise ValueError(f"poses: expected (n, {D_POSE}) metres, got {poses.shape}")
    if roots.shape != (len(poses), 3):
        raise ValueError(f"roots: expected ({len(poses)}, 3) metres, got {roots.shape}")
    if len(poses) < n_hist + 1:
        raise ValueError(f"poses: history too short, need at least {n_hist + 1} samples at "
                         f"{RATE_HZ:g} Hz, got {len(poses)}")
    if not (np.all(np.isfinite(poses)) and np.all(np.isfinite(roots))):
        raise ValueError("poses, roots: contain NaN or inf")
    return poses, roots


class HandTrajectoryAnticipator:
    """Anticipate right-hand trajectories with a GP-LCRF-style human model or a baseline.

    Parameters
    ----------
    human_model : {"gplvm", "ppca", "highdim", "none"}
    n_components : int
        Latent dimension of the GPLVM / PPCA.
    n_candidates : int
        Futures sampled per anticipation.
    keyframe_s : float
        Spacing of the anticipated poses, seconds.
    history_s, horizon_s : float
        Matched history and longest anticipation, seconds.
    lam : float, 1/m^2
        Target weight of Eq. 6.9.
    n_active, max_iter : int
        GPLVM active-set size and L-BFGS iterations.
    pose_iter : int
        L-BFGS iterations of Eq. 6.9 per pose.
    keep_bones : bool
        Solve Eq. 6.9 over configurations of the observed person: the bone lengths of the
        last observed pose are kept by a penalty of weight ``lam`` (as the IK start does).
        Without it ``h`` is free in 42-D and the solution stretches bones (by about 6 cm per
        bone, root mean square, on UTKinect) to reach any target, so the human score cannot
        tell a natural future from one this body cannot perform.
    model_weight : float or None
        Weight ``w`` of the human score; ``None`` chooses it on the training data.
    n_train_poses : int
        Poses subsampled (evenly in time) for the human models.
    n_calibration : int
        Training observation points used to choose ``model_weight``.
    random_state : int or None
        Seed of the active set, the probe windows and the calibration points.

    Attributes
    ----------
    library_ : MotionLibrary, the training windows futures are sampled from
    pose_model_ : GPLVM, PPCA or None, the human model
    match_scale_ : float, metres, ``s_d`` of the sampling prior
    transition_var_ : float, variance of the Gaussian transition (Eq. 6.6), latent units squared
        (metres squared for "highdim" and "none")
    lib_state_, lib_prev_state_ : (W, q) float, every window's state and the state
        ``history_s`` before it, in the space of the human model
    model_weight_ : float, the weight ``w`` used at anticipation
    """

    def __init__(self, human_model="gplvm", n_components=2, n_candidates=16, keyframe_s=0.5,
                 history_s=0.5, horizon_s=3.0, lam=1e4, n_active=250, max_iter=200,
                 pose_iter=15, keep_bones=True, model_weight=None, n_train_poses=3000,
                 n_calibration=60, random_state=None):
        self.human_model = human_model
        self.n_components = n_components
        self.n_candidates = n_candidates
        self.keyframe_s = keyframe_s
        self.history_s = history_s
        self.horizon_s = horizon_s
        self.lam = lam
        self.n_active = n_active
        self.max_iter = max_iter
        self.pose_iter = pose_iter
        self.keep_bones = keep_bones
        self.model_weight = model_weight
        self.n_train_poses = n_train_poses
        self.n_calibration = n_calibration
        self.random_state = random_state

    # ------------------------------------------------------------------ fit
    def _check_params(self):
        if self.human_model not in HUMAN_MODELS:
            raise ValueError(f"human_model: expected one of {HUMAN_MODELS}, got "
                             f"{self.human_model!r}")
        check_int(self, ("n_components", "n_candidates", "n_active", "n_train_poses"), 1)
        check_int(self, ("max_iter", "pose_iter", "n_calibration"), 0)
        # a keyframe rounded to zero samples at RATE_HZ makes no step to measure
        if not (np.isfinite(self.keyframe_s) and round(self.keyframe_s * RATE_HZ) >= 1):
            raise ValueError(f"keyframe_s: expected >= {0.5 / RATE_HZ:.3f} seconds (one sample at "
                             f"{RATE_HZ:g} Hz), got {self.keyframe_s!r}")
        if not (np.isfinite(self.horizon_s) and self.horizon_s > 0
                and np.isfinite(self.history_s) and self.history_s >= 0):
            raise ValueError(f"history_s, horizon_s: expected finite seconds, >= 0 and > 0, got "
                             f"{self.history_s!r}, {self.horizon_s!r}")
        if not (np.isfinite(self.lam) and self.lam >= 0):
            raise ValueError(f"lam: expected a finite weight >= 0 in 1/m^2, got {self.lam!r}")
        check_weight(self, "model_weight")

    def fit(self, sequences):
        """Learn the motion library, the human model and the weight ``w``.

        Parameters
        ----------
        sequences : list of motion_library.UniformSequence, training subjects only

        Returns
        -------
        self
        """
        self._check_params()
        if not sequences:
            raise ValueError("sequences: expected at least one training sequence")
        rng = np.random.default_rng(self.random_state)
        self.library_ = MotionLibrary(history_s=self.history_s, horizon_s=self.horizon_s).fit(
            sequences)
        lib = self.library_
        # sampling scale: median distance of a window to its nearest other-subject window
        probe = rng.choice(len(lib.descriptors_), size=min(200, len(lib.descriptors_)),
                           replace=False)
        nn = [np.min(lib.distances(lib.descriptors_[i], exclude_group=lib.groups_[i]))
              for i in probe]
        nn = np.asarray(nn)
        self.match_scale_ = float(np.median(nn[np.isfinite(nn)])) if np.isfinite(nn).any() else 0.1
        poses = np.concatenate([s.poses for s in sequences])
        take = np.linspace(0, len(poses) - 1, min(self.n_train_poses, len(poses))).astype(int)
        P = poses[take]
        k = int(round(self.keyframe_s * RATE_HZ))
        steps = np.concatenate([s.poses[k:] - s.poses[:-k] for s in sequences if len(s.poses) > k])
        if self.human_model == "gplvm":
            self.pose_model_ = GPLVM(n_components=self.n_components, n_active=self.n_active,
                                     max_iter=self.max_iter, random_state=rng.integers(2**31)).fit(P)
        elif self.human_model == "ppca":
            self.pose_model_ = PPCA(n_components=self.n_components).fit(P)
        else:
            self.pose_model_ = None
        if self.pose_model_ is not None:
            lat = [self.pose_model_.transform(s.poses[::k]) for s in sequences]
            d = np.concatenate([np.sum(np.diff(x, axis=0) ** 2, axis=1) for x in lat if len(x) > 1])
            self.transition_var_ = float(max(np.mean(d), 1e-9))
        else:
            self.transition_var_ = float(max(np.mean(np.sum(steps ** 2, axis=1)), 1e-9))
        self.lib_state_ = self._represent(lib.poses_)
        self.lib_prev_state_ = self._represent(lib.poses_ - lib.pose_velocity_)
        if self.human_model == "highdim":
            self.train_poses_ = P[:: max(1, len(P) // 1500)]
            d = self._nn_sq(self.train_poses_[::7], exclude_self=True)
            self.nn_var_ = float(max(np.mean(d), 1e-9))
        if self.model_weight is not None or self.human_model == "none":
            self.model_weight_ = 0.0 if self.model_weight is None else float(self.model_weight)
        else:
            self.model_weight_ = self._calibrate(sequences, self.n_calibration, rng)
        return self

    def _nn_sq(self, H, exclude_self=False):
        d = (np.sum(H ** 2, 1)[:, None] + np.sum(self.train_poses_ ** 2, 1)[None]
             - 2 * H @ self.train_poses_.T)
        if exclude_self:
            d[d < 1e-12] = np.inf
        return np.maximum(d.min(axis=1), 0.0)

    def calibration_points(self, sequences, n, rng):
        """Candidates of up to ``n`` observation points drawn from training sequences.

        Each point ends at a random labelled sample of a random sequence and looks
        ``horizon_s`` ahead; its candidates exclude the point's own subject (group).

        Returns
        -------
        list of (prior, pose_term, transition_term, mhd) tuples of (n_candidates,) float
            arrays: sampling log-prior, the two human terms of :meth:`_human_scores`, and
            each candidate's modified Hausdorff distance to the true hand path (metres).
        """
        nh, nf = self.library_.n_hist_, self.library_.n_future_
        out = []
        tries = 0
        while len(out) < n and tries < 20 * n:
            tries += 1
            s = sequences[rng.integers(len(sequences))]
            if len(s.times) < nh + nf + 2 or s.labels.max() < 0:
                continue
            i = int(rng.integers(nh, len(s.times) - nf))
            if s.labels[i] < 0:
                continue
            comp = self._candidates(s.poses[: i + 1], s.roots[: i + 1], self.horizon_s, rng,
                                    exclude_group=s.group)
            true = s.hands[i + 1: i + nf + 1]
            parts = np.array([c["human_parts"] for c in comp["futures"]]).reshape(-1, 2)
            e = [modified_hausdorff(c["hand"], true) for c in comp["futures"]]
            out.append((comp["prior"], parts[:, 0], parts[:, 1], np.asarray(e)))
        return out

    def _calibrate(self, sequences, n, rng):
        """Choose ``w`` minimising the top-1 MHD on training observation points."""
        errs = self.calibration_points(sequences, n, rng)
        if not errs:
            return 0.0
        best_w, best = 0.0, np.inf
        for w in _WEIGHT_GRID:
            mhd = np.mean([e[np.argmax(p + w * (a + b))] for p, a, b, e in errs])
            if mhd < best - 1e-9:
                best_w, best = w, mhd
        return best_w

    # ------------------------------------------------------------------ anticipation
    def _represent(self, H):
        """Rows of ``H`` (n, 42) in the space the human model measures dynamics in."""
        if self.pose_model_ is None:
            return np.asarray(H, dtype=np.float64)
        return self.pose_model_.transform(H)

    def _human_scores(self, key_poses, h_now, h_prev, windows):
        """Human part of the GP-LCRF log-likelihood of every candidate (Eq. 6.3-6.6).

        * the configuration potential of every anticipated keyframe pose: ``L(x, h)``
          (Eq. 6.4) for the latent models, a Gaussian on the nearest-training-pose distance
          for HighDim;
        * the Gaussian transition between the observed and the anticipated segment
          (Eq. 6.6), applied to the state and to its velocity over the matched history: the
          candidate's own state where its future starts (library window ``w``) must continue
          the observed ``(x_0, x_0 - x_-k)``, and the first keyframe must follow ``x_0``.

        Parameters
        ----------
        key_poses : (n, K, 42) float, metres, anticipated keyframe configurations
        h_now, h_prev : (42,) float, metres, last observed configuration and the one
            ``history_s`` before it
        windows : (n,) int, library windows the candidates were sampled from

        Returns
        -------
        pose_term, transition_term : (n,) float, log-likelihood units
        """
        n, K, D = key_poses.shape
        if self.human_model == "none":
            return np.zeros(n), np.zeros(n)
        x_now, x_prev = self._represent(np.vstack([h_now, h_prev]))
        xc, xc_prev = self.lib_state_[windows], self.lib_prev_state_[windows]
        jump = (np.sum((x_now - xc) ** 2, axis=1)
                + np.sum(((x_now - x_prev) - (xc - xc_prev)) ** 2, axis=1))
        flat = key_poses.reshape(n * K, D)
        if self.human_model == "highdim":
            pose_term = -self._nn_sq(flat).reshape(n, K).sum(axis=1) / (2 * self.nn_var_)
            first = key_poses[:, 0]
        else:
            X = self.pose_model_.transform(flat)
            pose_term = self.pose_model_.log_likelihood(X, flat).reshape(n, K).sum(axis=1)
            first = X.reshape(n, K, -1)[:, 0]
        step = np.sum((first - x_now) ** 2, axis=1)
        return pose_term, -(jump + step) / (2 * self.transition_var_)

    def _key_poses(self, h_now, targets):
        """Keyframe poses of every candidate toward its hand targets, (n, K, 42) metres.

        Eq. 6.9 (L-BFGS, all candidates of a keyframe solved together, each from the IK
        solution of its previous keyframe) for the latent models, IK for the others. With
        ``keep_bones`` the Eq. 6.9 poses keep the observed person's bone lengths.
        """
        n, K, _ = targets.shape
        out = np.empty((n, K, D_POSE))
        H = np.repeat(h_now[None], n, axis=0)
        lengths = bone_lengths(h_now)[0] if self.keep_bones else None
        for a in range(K):
            if self.human_model in ("gplvm", "ppca"):
                H, _ = synthesize_poses(self.pose_model_, H, targets[:, a], lam=self.lam,
                                        max_iter=self.pose_iter, lengths=lengths)
            else:
                H = np.stack([ik_pose(h, t) for h, t in zip(H, targets[:, a])])
            out[:, a] = H
        return out

    def _candidates(self, poses, roots, horizon_s, rng, exclude_group=None):
        lib = self.library_
        nh = lib.n_hist_
        desc = history_descriptor(poses, nh)
        d = lib.distances(desc, exclude_group=exclude_group)
        order = np.argsort(d)[: max(10 * self.n_candidates, 50)]
        order = order[np.isfinite(d[order])]
        logp = -d[order] ** 2 / (2 * self.match_scale_ ** 2)
        p = softmax(logp)
        n = min(self.n_candidates, int(np.count_nonzero(p > 0)), len(order))
        pick = rng.choice(len(order), size=n, replace=False, p=p)
        windows = order[pick]
        nf = int(round(min(horizon_s, self.horizon_s) * RATE_HZ))
        k = max(1, int(round(self.keyframe_s * RATE_HZ)))
        key_idx = np.unique(np.append(np.arange(k, nf + 1, k), nf))
        h_now, root_now = poses[-1], roots[-1]
        hand_now = h_now[RIGHT_HAND_SLICE]
        # the sampled motion gives the hand trajectory (Sec. 6.2.4: "the hand trajectory is
        # given"); the poses are generated to follow it and scored by the human model
        fut_hand, fut_root = lib.futures(windows, nf)
        hand = root_now + hand_now + fut_root[:, 1:] + fut_hand[:, 1:]
        key_poses = self._key_poses(h_now, hand_now + fut_hand[:, key_idx])
        key_roots = root_now + fut_root[:, key_idx]
        pose_term, trans_term = self._human_scores(key_poses, h_now, poses[-1 - nh], windows)
        futures = [{"hand": hand[c], "key_poses": key_poses[c], "key_roots": key_roots[c],
                    "human_parts": (float(pose_term[c]), float(trans_term[c])),
                    "labels": lib.labels_[w]} for c, w in enumerate(windows)]
        return {"futures": futures, "human": pose_term + trans_term, "prior": logp[pick],
                "times": np.arange(1, nf + 1) / RATE_HZ, "key_times": key_idx / RATE_HZ}

    def anticipate(self, poses, roots, horizon_s=None, top_k=3, random_state=None):
        """Distribution over the top-k futures of an observed history.

        Parameters
        ----------
        poses : (n, 42) float, metres, torso-relative configurations at ``RATE_HZ``
        roots : (n, 3) float, metres, torso positions
        horizon_s : float, seconds (default: the fitted ``horizon_s``)
        top_k : int
        random_state : int or None
            Seed of the future sampling.

        Returns
        -------
        list of HandFuture
            Most probable first; probabilities renormalised over the k returned (sum to 1).
        """
        if not hasattr(self, "library_"):
            raise RuntimeError("HandTrajectoryAnticipator: call fit first")
        poses, roots = _check_history(poses, roots, self.library_.n_hist_)
        horizon_s = _check_horizon(horizon_s, self.horizon_s)
        if not isinstance(top_k, (int, np.integer)) or top_k < 1:
            raise ValueError(f"top_k: expected int >= 1, got {top_k!r}")
        rng = np.random.default_rng(random_state)
        comp = self._candidates(poses, roots, horizon_s, rng)
        prob = softmax(comp["prior"] + self.model_weight_ * comp["human"])
        order = np.argsort(-prob, kind="stable")[:top_k]
        p = prob[order] / prob[order].sum()
        return [HandFuture(probability=float(pi), times=comp["times"],
                           hand=comp["futures"][i]["hand"], key_times=comp["key_times"],
                           key_poses=comp["futures"][i]["key_poses"],
                           key_roots=comp["futures"][i]["key_roots"],
                           action_now=int(comp["futures"][i]["labels"][0]),
                           action_next=int(comp["futures"][i]["labels"][1]))
                for pi, i in zip(p, order)]

    # ------------------------------------------------------------------ persistence
    _HYPER = ("n_components", "n_candidates", "keyframe_s", "history_s", "horizon_s", "lam",
              "n_active", "max_iter", "pose_iter", "n_train_poses", "n_calibration", "keep_bones")

    def save(self, path):
        """Write the fitted GP-LCRF hand model to the ``.npz`` file ``path`` (no pickles).

        The GPLVM, the scalars and the latent states of the library windows are stored exactly;
        the motion library as its training sequences to 0.1 mm (``MotionLibrary.to_npz_dict``),
        from which ``load`` rebuilds the windows.
        """
        if self.human_model != "gplvm" or not hasattr(self, "library_"):
            raise RuntimeError("save: only a fitted human_model='gplvm' anticipator is saved")
        d = {"hyper": np.array([float(getattr(self, k)) for k in self._HYPER]),
             "scalars": np.array([self.match_scale_, self.transition_var_, self.model_weight_]),
             "lib_state": self.lib_state_, "lib_prev_state": self.lib_prev_state_}
        d.update({"gplvm_" + k: v for k, v in self.pose_model_.to_npz_dict().items()})
        d.update(self.library_.to_npz_dict())
        np.savez_compressed(path, **d)

    @classmethod
    def load(cls, path) -> "HandTrajectoryAnticipator":
        """Read a model written by ``save`` from ``path`` (``allow_pickle=False``).

        Raises
        ------
        ValueError
            Arrays that do not fit together (``GPLVM.from_npz_dict``, the library states).
        """
        with np.load(path, allow_pickle=False) as z:
            d = {k: z[k] for k in z.files}
        hyper = dict(zip(cls._HYPER, d["hyper"].tolist()))
        for k in ("n_components", "n_candidates", "n_active", "max_iter", "pose_iter",
                  "n_train_poses", "n_calibration"):
            hyper[k] = int(hyper[k])
        hyper["keep_bones"] = bool(hyper["keep_bones"])
        m = cls(human_model="gplvm", **hyper)
        m.match_scale_, m.transition_var_, m.model_weight_ = (float(v) for v in d["scalars"])
        m.pose_model_ = GPLVM.from_npz_dict({k[6:]: v for k, v in d.items()
                                             if k.startswith("gplvm_")})
        m.library_ = MotionLibrary.from_npz_dict(d)
        m.lib_state_, m.lib_prev_state_ = d["lib_state"], d["lib_prev_state"]
        if m.lib_state_.shape != (len(m.library_.poses_), m.n_components):
            raise ValueError(f"{path}: lib_state does not match the motion library")
        return m


class NearestNeighbourFuture:
    """Baseline: copy the future of the nearest training window in the high-dimensional space.

    The window descriptor is the 42-D configuration and its change over the matched history
    (84-D, metres); the anticipated hand is the current hand plus the neighbour's displacement.

    Parameters
    ----------
    history_s, horizon_s : float, seconds
        Matched history and longest anticipation.
    """

    def __init__(self, history_s=0.5, horizon_s=3.0):
        self.history_s = history_s
        self.horizon_s = horizon_s

    def fit(self, sequences):
        """Index the windows of training sequences (list of ``UniformSequence``); returns self."""
        self.library_ = MotionLibrary(history_s=self.history_s, horizon_s=self.horizon_s).fit(
            sequences)
        self.desc_ = np.hstack([self.library_.poses_, self.library_.pose_velocity_])
        return self

    def predict(self, poses, roots, horizon_s=None):
        """World right-hand trajectory after the last observation.

        Parameters
        ----------
        poses : (n, 42) float, metres, torso-relative configurations at ``RATE_HZ``
        roots : (n, 3) float, metres, torso positions
        horizon_s : float, seconds, in (0, fitted ``horizon_s``] (default: the fitted one)

        Returns
        -------
        (m, 3) float, metres, at ``RATE_HZ``, m = round(horizon_s * RATE_HZ)
        """
        if not hasattr(self, "library_"):
            raise RuntimeError("NearestNeighbourFuture: call fit first")
        lib = self.library_
        poses, roots = _check_history(poses, roots, lib.n_hist_)
        horizon_s = _check_horizon(horizon_s, self.horizon_s)
        nf = int(round(horizon_s * RATE_HZ))
        q = np.concatenate([poses[-1], poses[-1] - poses[-1 - lib.n_hist_]])
        w = int(np.argmin(np.linalg.norm(self.desc_ - q, axis=1)))
        hand_now = roots[-1] + poses[-1, RIGHT_HAND_SLICE]
        fut_hand, fut_root = lib.futures([w], nf)
        return hand_now + fut_root[0, 1:] + fut_hand[0, 1:]
