"""Anticipating the next sub-activities and affordances by sampling futures (Sec. 6.2.4).

Given the observed segments of a video, the CRF's filtered belief over the current state and
its transitions propose the likely next states; for each, future object and human box
trajectories are *sampled* from training segments of that state (their motion, applied to where
the human and the object are now), the sampled segment's features are computed, and its most
likely labels are inferred by maximising the conditional likelihood (Eq. 6.7) given the sampled
observations. Futures are rolled out segment by segment (a beam of the most likely ones) until
they cover the horizon; their normalised scores are the distribution over futures, from which
frame-level label distributions (top-1 and top-3) follow.

The variants of Table 6.1 differ in how a sampled future is scored and timed:

======================  ===================================================================
``"atcrf-kgs"``          CRF only; every future segment has the fixed median duration (a
                         fixed temporal structure)
``"atcrf"``              CRF only; segment durations are sampled with the trajectories
``"highdim"``            + Gaussian on the distance of the sampled human node ``h`` to its
                         nearest training ``h*`` and a Gaussian transition ``h_{t-1} -> h_t``
``"ppca"``               + Eq. 6.4 likelihood and latent transition (Eq. 6.6) under PPCA
``"gplvm"``              + Eq. 6.4 likelihood and latent transition under the GPLVM (GP-LCRF)
``"chance"``             labels drawn uniformly at random
======================  ===================================================================

The weight of the human terms is chosen on the training videos (templates from the same video
excluded), never on test data.

What every CRF variant shares (they belong to the CRF and to the sampling of futures, not to
the human model that tells the variants apart):

* ``use_object_type``: the observed class of the tracked object (the video's ``object_type``)
  is an object feature of every segment (``cad_features.object_type_features``);
* ``history_order=2``: the anticipatory transition conditions on the two latest states (the
  activity grammar, ``temporal_crf.py``), the history inferred by the CRF, never read;
* ``match_context``: a future segment of state ``s`` is sampled from training segments of ``s``
  with the same object class that followed the same state, when there are enough of them
  (``n_samples``), falling back to the same object class, then to any segment of ``s``. The
  sampled segment brings its duration, so the duration of a future segment depends on its
  label, its predecessor and the object (a per-label duration model conditioned on context).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .cad120 import AFFORDANCES, FRAME_RATE_HZ, SUB_ACTIVITIES
from .cad_features import human_configuration, object_type_features, segment_features
from .checks import check_int, check_weight
from .gplvm import GPLVM
from .ppca import PPCA
from .temporal_crf import TemporalCRF

__all__ = ["VARIANTS", "Future", "ActivityAnticipator", "frame_label_distribution"]

VARIANTS = ("chance", "atcrf-kgs", "atcrf", "highdim", "ppca", "gplvm")
_WEIGHTS = (0.0, 0.01, 0.03, 0.1, 0.3, 1.0)


@dataclass(frozen=True)
class Future:
    """One anticipated future: consecutive segments after the observation.

    Attributes
    ----------
    probability : float, in [0, 1]; the futures of one anticipation sum to 1
    sub_activities, affordances : tuple of k int, labels (``cad120.SUB_ACTIVITIES``,
        ``cad120.AFFORDANCES`` indices) of the future segments
    durations_s : tuple of k float, seconds
    human_boxes : (k, 4) float, normalised image coordinates, anticipated human box at the end
        of each future segment
    """

    probability: float
    sub_activities: tuple
    affordances: tuple
    durations_s: tuple
    human_boxes: np.ndarray


class _Beam(NamedTuple):
    """A future being rolled out: its score and the state of its last segment (``_rollout``)."""

    log_score: float            # sum of the scores of the future segments so far
    belief: np.ndarray          # (S,) log-belief over the state of the last segment
    human_box: np.ndarray       # (4,) human box at the end of the last segment
    object_box: np.ndarray      # (4,) object box there
    h: np.ndarray               # (D_CONFIG,) human configuration of the last segment
    elapsed_s: float            # seconds covered by the future segments
    sub_activities: tuple       # labels of the future segments
    affordances: tuple
    durations_s: tuple
    human_boxes: tuple          # human box at the end of each future segment
    phi: np.ndarray             # features of the last segment
    state: int                  # its MAP state (row of ``TemporalCRF.states_``)
    prev_state: int             # the state of the segment before it


def _lse(x):
    m = np.max(x)
    return m + np.log(np.sum(np.exp(x - m)))


def _observed(segments, context=None):
    """Features (n, F + len(context)) of observed segments; ``context`` (c,) is appended."""
    phi = np.stack([segment_features(s.human_boxes, s.object_boxes, s.duration_s)
                    for s in segments])
    if context is not None and len(context):
        phi = np.hstack([phi, np.broadcast_to(context, (len(phi), len(context)))])
    return phi


class ActivityAnticipator:
    """GP-LCRF anticipation of sub-activities and object affordances (and its baselines).

    Parameters
    ----------
    variant : one of ``VARIANTS``
    n_components : int
        Latent dimension (PPCA / GPLVM).
    n_beams : int
        Futures kept while rolling out.
    n_states : int
        Next states proposed per future and step.
    n_samples : int
        Trajectory samples per proposed state.
    latent_weight : float or None
        Weight of the human terms (>= 0); ``None`` chooses it on the training videos.
    n_active, max_iter : int
        GPLVM active set and L-BFGS iterations.
    crf_C, crf_epochs : float, int
        Structured SVM regularisation and epochs.
    n_calibration : int
        Training observation points used to choose ``latent_weight``.
    use_object_type : bool
        Append the one-hot object class to the segment features.
    history_order : int
        Order of the anticipatory transition (1 or 2, ``TemporalCRF``).
    match_context : bool
        Sample future segments from training segments with the same object class and
        predecessor state when possible.
    latent_transition : ``"identity"`` or ``"learned"``
        Mean of the Gaussian transition of the human node (Eq. 6.6, see ``_transition``).
    calibration : ``"in-sample"`` or ``"cross-fit"``
        How ``latent_weight=None`` is chosen on the training videos (``_calibration_cache``).
    random_state : int or None
        Seed of the CRF's descent, the GPLVM's active set and the calibration points.

    Attributes
    ----------
    crf_ : TemporalCRF, learned on the training videos
    latent_model_ : GPLVM, PPCA or None (variants without a latent human node)
    latent_weight_ : float, the weight of the human terms used at anticipation
    templates_ : (T, 4) int, (video, segment, sub-activity, affordance) of every training segment,
        the segments futures are sampled from
    videos_ : list of cad120.Video, the training videos
    n_videos_ : int, how many
    """

    def __init__(self, variant="gplvm", n_components=2, n_beams=8, n_states=4, n_samples=2,
                 latent_weight=None, n_active=300, max_iter=200, crf_C=10.0, crf_epochs=40,
                 n_calibration=150, use_object_type=True, history_order=2, match_context=True,
                 latent_transition="identity", calibration="in-sample", random_state=None):
        self.variant = variant
        self.n_components = n_components
        self.n_beams = n_beams
        self.n_states = n_states
        self.n_samples = n_samples
        self.latent_weight = latent_weight
        self.n_active = n_active
        self.max_iter = max_iter
        self.crf_C = crf_C
        self.crf_epochs = crf_epochs
        self.n_calibration = n_calibration
        self.use_object_type = use_object_type
        self.history_order = history_order
        self.match_context = match_context
        self.latent_transition = latent_transition
        self.calibration = calibration
        self.random_state = random_state

    # ------------------------------------------------------------------ learning
    def _check_params(self):
        if self.variant not in VARIANTS:
            raise ValueError(f"variant: expected one of {VARIANTS}, got {self.variant!r}")
        if self.latent_transition not in ("identity", "learned"):
            raise ValueError(f"latent_transition: expected 'identity' or 'learned', got "
                             f"{self.latent_transition!r}")
        if self.calibration not in ("in-sample", "cross-fit"):
            raise ValueError(f"calibration: expected 'in-sample' or 'cross-fit', got "
                             f"{self.calibration!r}")
        check_int(self, ("n_beams", "n_states", "n_samples", "n_calibration"), 1)
        check_weight(self, "latent_weight")

    def fit(self, videos):
        """Learn the CRF, the human model and the human-term weight from training videos.

        Parameters
        ----------
        videos : sequence of cad120.Video, training subjects only

        Returns
        -------
        self
        """
        self._check_params()
        if not videos:
            raise ValueError("videos: expected at least one training video")
        rng = np.random.default_rng(self.random_state)
        # a draw that once made a seed nothing used; kept so that the seeds drawn below (CRF,
        # GPLVM, calibration) and with them the reported results stay the same
        rng.integers(2**31)
        self.n_videos_ = len(videos)
        if self.variant == "chance":
            return self
        self.object_types_ = tuple(sorted({v.object_type for v in videos})) \
            if self.use_object_type else ()
        seqs, tmpl = [], []
        for vi, v in enumerate(videos):
            phi = _observed(v.segments, self._context(v.object_type))
            seqs.append((phi, np.array([s.sub_activity for s in v.segments]),
                         np.array([s.affordance for s in v.segments])))
            for si, s in enumerate(v.segments):
                tmpl.append((vi, si, s.sub_activity, s.affordance))
        self.crf_ = TemporalCRF(n_sub_activities=len(SUB_ACTIVITIES),
                                n_affordances=len(AFFORDANCES), C=self.crf_C,
                                n_epochs=self.crf_epochs, history_order=self.history_order,
                                random_state=int(rng.integers(2**31))).fit(seqs)
        self.videos_ = list(videos)
        self.templates_ = np.asarray(tmpl, dtype=np.int64)
        state_index = {tuple(p): i for i, p in enumerate(self.crf_.states_.tolist())}
        self.template_state_ = np.array([state_index[(a, o)] for _, _, a, o in tmpl])
        start = self.crf_.start_state
        self.template_prev_state_ = np.array(
            [start if si == 0 else self.template_state_[k - 1]
             for k, (vi, si, _, _) in enumerate(tmpl)])
        obj_index = {o: i for i, o in enumerate(sorted({v.object_type for v in videos}))}
        self.template_object_ = np.array([obj_index[videos[vi].object_type]
                                          for vi, _, _, _ in tmpl])
        self.object_index_ = obj_index
        self.template_h_ = np.stack([human_configuration(videos[vi].segments[si].human_boxes)
                                     for vi, si, _, _ in tmpl])
        self.median_duration_s_ = float(np.median([videos[vi].segments[si].duration_s
                                                   for vi, si, _, _ in tmpl]))
        # previous-segment configurations for the transition variance
        prev = [(k - 1, k) for k in range(1, len(tmpl)) if tmpl[k][0] == tmpl[k - 1][0]]
        H = self.template_h_
        if self.variant == "gplvm":
            self.latent_model_ = GPLVM(n_components=self.n_components, n_active=self.n_active,
                                       max_iter=self.max_iter,
                                       random_state=int(rng.integers(2**31))).fit(H)
        elif self.variant == "ppca":
            self.latent_model_ = PPCA(n_components=self.n_components).fit(H)
        else:
            self.latent_model_ = None
        # the human node of every template in the space its transition lives in (latent x, or
        # h itself for HighDim), and the template that preceded it in its video (-1: none)
        Z = self.latent_model_.transform(H) if self.latent_model_ is not None else H
        self.template_z_ = Z
        self.template_pred_ = np.full(len(tmpl), -1, dtype=np.int64)
        for i, j in prev:
            self.template_pred_[j] = i
        self.transition_var_ = float(np.mean([np.sum((Z[j] - Z[i]) ** 2) for i, j in prev]))
        if self.variant == "highdim":
            d = np.sum((H[:, None] - H[None]) ** 2, axis=2)
            np.fill_diagonal(d, np.inf)
            self.nn_var_ = float(np.mean(d.min(axis=1)))
        if self.variant in ("highdim", "ppca", "gplvm") and self.latent_weight is None:
            self.latent_weight_ = self._calibrate(rng)
        else:
            self.latent_weight_ = float(self.latent_weight or 0.0)
        return self

    def _context(self, object_type):
        """Object-class features of a video, (len(object_types_),)."""
        return object_type_features(object_type, self.object_types_)

    # ------------------------------------------------------------------ human terms
    def _transition(self, Z, z_prev, template_ids):
        """Log of the Gaussian transition of the human node (Eq. 6.6), (n,).

        ``"identity"``: ``N(z_t; z_{t-1}, var)``, the thesis's zero-mean displacement.
        ``"learned"``: the mean displacement is the one of the sampled training transition,
        ``N(z_t - z_{t-1}; z_k - z_pred(k), var)`` for template ``k`` sampled with its
        predecessor ``pred(k)``; as ``z_t = z_k`` this is ``N(z_pred(k); z_{t-1}, var)``:
        futures that followed a human configuration like the current one score higher.
        Templates without a predecessor get the mean of the others.
        """
        if self.latent_transition == "identity":
            return -np.sum((Z - z_prev) ** 2, axis=1) / (2 * self.transition_var_)
        pred = self.template_pred_[np.asarray(template_ids)]
        out = np.zeros(len(pred))
        ok = pred >= 0
        if np.any(ok):
            zp = self.template_z_[pred[ok]]
            out[ok] = -np.sum((zp - z_prev) ** 2, axis=1) / (2 * self.transition_var_)
            out[~ok] = out[ok].mean()
        return out

    def _human_scores(self, H, h_prev, template_ids):
        """Log of the human potentials of sampled segments (Eq. 6.3, 6.4, 6.6), (n,).

        ``H`` (n, D_CONFIG): sampled human nodes; ``h_prev`` (D_CONFIG,): the one before them;
        ``template_ids`` (n,): the training segments they were sampled from.
        """
        if self.variant in ("atcrf", "atcrf-kgs"):
            return np.zeros(len(H))
        if self.variant == "highdim":
            d = (np.sum(H ** 2, 1)[:, None] + np.sum(self.template_h_ ** 2, 1)[None]
                 - 2 * H @ self.template_h_.T).min(axis=1)
            return (-np.maximum(d, 0) / (2 * self.nn_var_)
                    + self._transition(H, h_prev, template_ids))
        m = self.latent_model_
        X = m.transform(np.vstack([H, h_prev[None]]))
        L = m.log_likelihood(X[:-1], H)
        return L + self._transition(X[:-1], X[-1], template_ids)

    # ------------------------------------------------------------------ anticipation
    def _candidates(self, s, allowed, obj, prev):
        """Training segments to sample a future segment of state ``s`` from (indices)."""
        cand = np.flatnonzero((self.template_state_ == s) & allowed)
        if not self.match_context or len(cand) <= self.n_samples:
            return cand
        same_obj = cand[self.template_object_[cand] == obj]
        same_both = same_obj[self.template_prev_state_[same_obj] == prev]
        for tier in (same_both, same_obj):
            if len(tier) >= self.n_samples:
                return tier
        return cand

    def _expand(self, beam, rng, allowed, context, obj):
        """Sampled next segments of one ``_Beam``.

        Returns ``None`` if no training segment can be sampled, else ``(crf score (n,), human
        score (n,), inferred state (n,), log-posterior over states (n, S), generated segments,
        their human configurations (n, D_CONFIG))``; a generated segment is ``(proposed state,
        human boxes, object boxes, duration s, features, template index)``.
        """
        crf = self.crf_
        hb_end, ob_end, h_prev = beam.human_box, beam.object_box, beam.h
        cur_state = beam.state
        prior = crf.next_state_prior(beam.belief, beam.phi, prev_state=beam.prev_state)
        log_q = prior - _lse(prior)                   # proposal over next states
        gen = []
        for s in np.argsort(-prior)[: self.n_states]:
            cand = self._candidates(s, allowed, obj, cur_state)
            if len(cand) == 0:
                continue
            for k in rng.choice(cand, size=min(self.n_samples, len(cand)), replace=False):
                vi, si = self.templates_[k, :2]
                seg = self.videos_[vi].segments[si]
                hb, ob = seg.human_boxes, seg.object_boxes
                if self.variant == "atcrf-kgs":
                    n = max(2, int(round(self.median_duration_s_ * FRAME_RATE_HZ)))
                    idx = np.linspace(0, len(hb) - 1, n).round().astype(int)
                    hb, ob = hb[idx], ob[idx]
                dur = len(hb) / FRAME_RATE_HZ
                hb = np.clip(hb_end + (hb - hb[0]), 0.0, 1.0)
                ob = np.clip(ob_end + (ob - ob[0]), 0.0, 1.0)
                gen.append((s, hb, ob, dur,
                            np.concatenate([segment_features(hb, ob, dur), context]), k))
        if not gen:
            return None
        F = np.stack([g[4] for g in gen])
        post = prior[None, :] + crf.state_scores(F)
        best = np.argmax(post, axis=1)
        norm = post.max(axis=1) + np.log(np.sum(np.exp(post - post.max(axis=1, keepdims=True)), 1))
        # proposal probability of the state times the CRF's conditional probability of the
        # inferred labels given the sampled observations (Eq. 6.7 conditioned on L, H)
        crf_score = log_q[[g[0] for g in gen]] + post[np.arange(len(gen)), best] - norm
        Hs = np.stack([human_configuration(g[1]) for g in gen])
        human = self._human_scores(Hs, h_prev, [g[5] for g in gen])
        return crf_score, human, best, post - norm[:, None], gen, Hs

    def _calibration_points(self, rng):
        """Training observation points ``(video index, t)`` used to choose the weight."""
        pts = [(vi, t) for vi, v in enumerate(self.videos_) for t in range(1, len(v.segments))]
        pick = rng.choice(len(pts), size=min(self.n_calibration, len(pts)), replace=False)
        return [pts[j] + (int(j),) for j in pick]

    def _calibration_cache(self, rng):
        """Sampled next segments at the calibration points, scored without the human weight.

        Returns a list of ``(crf score (n,), human score (n,), inferred (a, o) (n, 2), true a,
        true o)``. ``calibration="in-sample"``: the CRF of the model itself (learned on these
        videos), templates of the same video excluded. ``"cross-fit"``: for every training
        subject, a CRF-only anticipator learned on the *other* training subjects samples and
        labels the futures of that subject's points (templates of the subject excluded, as at
        test time), and the model's own human terms score them; the CRF is then as
        (un)certain as on a new subject, so the weight is not chosen against an over-confident
        in-sample CRF.
        """
        points = self._calibration_points(rng)
        cache = []
        subjects = sorted({v.subject for v in self.videos_})
        if self.calibration == "in-sample" or len(subjects) < 2:
            for vi, t, j in points:
                v = self.videos_[vi]
                context = self._context(v.object_type)
                beam = self._initial_beam(v.segments[:t], context)
                out = self._expand(beam, np.random.default_rng(j),
                                   self.templates_[:, 0] != vi, context,
                                   self.object_index_.get(v.object_type, -1))
                if out is not None:
                    cache.append((out[0], out[1], self.crf_.states_[out[2]],
                                  v.segments[t].sub_activity, v.segments[t].affordance))
            return cache
        full_index = {(int(vi), int(si)): k for k, (vi, si) in enumerate(self.templates_[:, :2])}
        for g in subjects:
            inside = [vi for vi, v in enumerate(self.videos_) if v.subject != g]
            sub = ActivityAnticipator(
                variant="atcrf", n_beams=self.n_beams, n_states=self.n_states,
                n_samples=self.n_samples, crf_C=self.crf_C, crf_epochs=self.crf_epochs,
                use_object_type=self.use_object_type, history_order=self.history_order,
                match_context=self.match_context, random_state=int(rng.integers(2**31)),
            ).fit([self.videos_[vi] for vi in inside])
            everything = np.ones(len(sub.templates_), dtype=bool)
            for vi, t, j in points:
                v = self.videos_[vi]
                if v.subject != g:
                    continue
                context = sub._context(v.object_type)
                beam = sub._initial_beam(v.segments[:t], context)
                out = sub._expand(beam, np.random.default_rng(j), everything, context,
                                  sub.object_index_.get(v.object_type, -1))
                if out is None:
                    continue
                crf_score, _, best, _, gen, Hs = out
                ids = [full_index[(inside[int(sub.templates_[k, 0])], int(sub.templates_[k, 1]))]
                       for *_, k in gen]
                human = self._human_scores(Hs, beam.h, ids)
                cache.append((crf_score, human, sub.crf_.states_[best],
                              v.segments[t].sub_activity, v.segments[t].affordance))
        return cache

    def _calibrate(self, rng):
        """Choose the human-term weight by next-segment accuracy on the training videos."""
        cache = self._calibration_cache(rng)
        best_w, best = 0.0, -np.inf
        for w in _WEIGHTS:
            acc = []
            for crf_score, human, labels, a_true, o_true in cache:
                sc = crf_score + w * human
                p = np.exp(sc - sc.max())
                p_a = np.bincount(labels[:, 0], p, len(SUB_ACTIVITIES))
                p_o = np.bincount(labels[:, 1], p, len(AFFORDANCES))
                acc.append(0.5 * ((np.argmax(p_a) == a_true) + (np.argmax(p_o) == o_true)))
            if np.mean(acc) > best + 1e-9:
                best_w, best = w, float(np.mean(acc))
        return best_w

    def _initial_beam(self, observed, context):
        """The ``_Beam`` of the observed segments: nothing anticipated yet."""
        phi = _observed(observed, context)
        last = observed[-1]
        path = self.crf_.map_states(phi)
        prev = int(path[-2]) if len(path) > 1 else self.crf_.start_state
        return _Beam(0.0, self.crf_.forward(phi), last.human_boxes[-1], last.object_boxes[-1],
                     human_configuration(last.human_boxes), 0.0, (), (), (), (), phi[-1],
                     int(path[-1]), prev)

    def _rollout(self, observed, horizon_s, weight, rng, object_type=None, exclude_video=None):
        crf = self.crf_
        context = self._context(object_type)
        obj = self.object_index_.get(object_type, -1)
        beams = [self._initial_beam(observed, context)]
        done = []
        allowed = np.ones(len(self.templates_), dtype=bool)
        if exclude_video is not None:
            allowed &= self.templates_[:, 0] != exclude_video
        while beams:
            expanded = []
            for beam in beams:
                out = self._expand(beam, rng, allowed, context, obj)
                if out is None:
                    continue
                crf_score, human, best, log_post, gen, Hs = out
                score = crf_score + weight * human if weight else crf_score
                for i, (s, hb, ob, dur, f, _) in enumerate(gen):
                    a, o = crf.states_[best[i]]
                    expanded.append(_Beam(
                        beam.log_score + score[i], log_post[i], hb[-1], ob[-1], Hs[i],
                        beam.elapsed_s + dur, beam.sub_activities + (int(a),),
                        beam.affordances + (int(o),), beam.durations_s + (dur,),
                        beam.human_boxes + (hb[-1],), f, int(best[i]), beam.state))
            expanded.sort(key=lambda b: -b.log_score)
            beams = []
            for b in expanded[: self.n_beams]:
                (done if b.elapsed_s >= horizon_s else beams).append(b)
            if len(done) >= self.n_beams:
                break
        done.sort(key=lambda b: -b.log_score)
        done = done[: self.n_beams]
        if not done:
            return []
        lps = np.array([b.log_score for b in done])
        p = np.exp(lps - _lse(lps))
        return [Future(probability=float(pi), sub_activities=b.sub_activities,
                       affordances=b.affordances, durations_s=b.durations_s,
                       human_boxes=np.asarray(b.human_boxes))
                for pi, b in zip(p, done)]

    def anticipate(self, observed_segments, horizon_s=3.0, random_state=None, object_type=None):
        """Distribution over futures after the observed segments.

        Parameters
        ----------
        observed_segments : sequence of cad120.Segment (at least one)
        horizon_s : float, seconds (> 0)
        random_state : int or None
            Seed of the trajectory sampling.
        object_type : str or None
            Class of the tracked object (``cad120.Video.object_type``); ``None`` or a class
            not seen in training is treated as unknown.

        Returns
        -------
        list of Future, most probable first; probabilities sum to 1.
        """
        if not hasattr(self, "n_videos_"):
            raise RuntimeError("ActivityAnticipator: call fit first")
        if len(observed_segments) == 0:
            raise ValueError("observed_segments: expected at least one observed segment")
        # an infinite horizon would roll futures out for ever
        if not (np.isfinite(horizon_s) and horizon_s > 0):
            raise ValueError(f"horizon_s: expected a finite float > 0 seconds, got {horizon_s}")
        rng = np.random.default_rng(random_state)
        if self.variant == "chance":
            n = int(np.ceil(horizon_s / 1.0))
            return [Future(probability=1.0,
                           sub_activities=tuple(int(x) for x in rng.integers(len(SUB_ACTIVITIES), size=n)),
                           affordances=tuple(int(x) for x in rng.integers(len(AFFORDANCES), size=n)),
                           durations_s=(1.0,) * n, human_boxes=np.zeros((n, 4)))]
        return self._rollout(observed_segments, horizon_s, self.latent_weight_, rng,
                             object_type=object_type)


def frame_label_distribution(futures, times_s, n_sub=len(SUB_ACTIVITIES),
                             n_aff=len(AFFORDANCES)) -> tuple:
    """Per-frame label distributions implied by the futures.

    A frame at time ``t`` takes the labels of the future segment that covers it (the last one
    beyond the futures' end), weighted by the future's probability.

    Parameters
    ----------
    futures : list of Future, at least one
    times_s : (m,) float, seconds after the observation (finite, >= 0)
    n_sub, n_aff : int, numbers of sub-activity and affordance labels

    Returns
    -------
    p_sub : (m, n_sub) float, rows sum to 1
    p_aff : (m, n_aff) float, rows sum to 1
    """
    if len(futures) == 0:
        raise ValueError("futures: expected at least one Future (anticipate returned none)")
    times_s = np.asarray(times_s, dtype=np.float64)
    if times_s.ndim != 1 or not np.all(np.isfinite(times_s)) or np.any(times_s < 0):
        raise ValueError(f"times_s: expected (m,) finite seconds >= 0, got shape {times_s.shape}")
    p_sub = np.zeros((len(times_s), n_sub))
    p_aff = np.zeros((len(times_s), n_aff))
    for f in futures:
        ends = np.cumsum(f.durations_s)
        k = np.minimum(np.searchsorted(ends, times_s, side="left"), len(ends) - 1)
        p_sub[np.arange(len(times_s)), np.asarray(f.sub_activities)[k]] += f.probability
        p_aff[np.arange(len(times_s)), np.asarray(f.affordances)[k]] += f.probability
    return p_sub / p_sub.sum(1, keepdims=True), p_aff / p_aff.sum(1, keepdims=True)
