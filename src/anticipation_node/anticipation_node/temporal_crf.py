"""ATCRF-style temporal CRF over segments, learned max-margin (Eq. 6.2, 6.5, 6.7).

Each temporal segment t carries a sub-activity node ``A_t`` and the affordance node ``O_t`` of
the (one, in the 2-D box data) tracked object; the observations are the segment features
``phi_t`` (human node H, object location node L and their relations, ``cad_features.py``). The
log-potentials are linear in the weights:

* ``psi(A_t, H_t)``:  ``W_A[a] . phi_t``;        ``psi(O_t, L_t)``: ``W_O[o] . phi_t``;
* ``psi(A_t, O_t)``:  ``W_AO[a, o]``;
* temporal (Eq. 6.5): ``T_A[a_{t-1}, a_t] + T_O[o_{t-1}, o_t]``.

(With one object per video the object-object term of Eq. 6.2 is empty.) The joint state of a
segment is the pair ``(a, o)``; only pairs seen in training are allowed. Learning is max-margin
(structured SVM with the Hamming loss over the chain) by averaged stochastic subgradient descent
with the Pegasos step size, the loss-augmented argmax computed by Viterbi. The thesis learns the
same objective by the cutting-plane method [65]; the optimum is the same, the solver differs.
``forward`` gives filtered beliefs over the state of the last observed segment, used by
anticipation.

Anticipatory transition. Learned for detection, the temporal weights stay near zero whenever the
unary terms already separate the labels, so they say little about what comes *next*. The
potential ``(A_{t+1}, O_{t+1}) | (A_t, O_t), phi_t`` used to propose the next state is
therefore learned max-margin on its own task, predicting the state of segment t+1 from the true
state and features of segment t (multiclass hinge, the same averaged subgradient solver):
``score(s') = N[s, s'] + V[s'] . phi_t``.

Activity grammar (``history_order=2``). CAD-120's sub-activities follow scripted orders
(reaching -> moving -> placing -> reaching ...), and what follows "moving" depends on what came
before it. With ``history_order=2`` the anticipatory transition also conditions on the state of
the segment before (``START`` for the first segment), a second-order chain in the spirit of the
temporal edges of Eq. 6.5: ``score(s') = N[s, s'] + M[s_prev, s'] + P[(s_prev, s), s'] +
V[s'] . phi_t``, with one row of ``P`` per (previous, current) pair seen in training (pairs never
seen add nothing). The history labels are the true ones in training and the inferred (MAP)
ones at anticipation time: labels are never read at test time.
"""
from __future__ import annotations

import numpy as np
from scipy.special import logsumexp

from .checks import check_fitted, check_matrix, check_vector

__all__ = ["TemporalCRF"]


class TemporalCRF:
    """Chain CRF over (sub-activity, affordance) segment states.

    Parameters
    ----------
    n_sub_activities, n_affordances : int
        Numbers of labels; labels are indices ``0 .. n - 1``.
    C : float > 0
        Inverse regularisation: ``lambda = 1 / (C * n_sequences)``.
    n_epochs : int >= 1
        Passes of stochastic subgradient descent over the sequences.
    history_order : int
        1: the anticipatory transition sees the current state; 2: also the previous one.
    random_state : int or None
        Seed of the sequence order of stochastic descent.

    Attributes
    ----------
    states_ : (S, 2) int, the (sub-activity, affordance) pairs seen in training; a state is a row
    feature_mean_, feature_scale_ : (F,) float, standardisation of the segment features
    weights_ : list of (W_A (A, F), W_O (O, F), W_AO (A, O), T_A (A, A), T_O (O, O)), the
        averaged detection weights
    next_weights_ : (N (S, S), V (S, F)), the anticipatory transition
    history_weights_ : (M (S + 1, S), P (k, S)), its second-order terms (zeros for order 1)
    pair_index_ : dict (previous state, state) -> row of ``P``;  pair_table_ : (S + 1, S) int,
        the same as a table (-1: a pair never seen)
    n_features_in_ : int, F
    """

    def __init__(self, n_sub_activities=11, n_affordances=13, C=1.0, n_epochs=40,
                 history_order=1, random_state=None):
        self.n_sub_activities = n_sub_activities
        self.n_affordances = n_affordances
        self.C = C
        self.n_epochs = n_epochs
        self.history_order = history_order
        self.random_state = random_state

    # -------------------------------------------------------------- potentials
    def _standardise(self, phi):
        return (np.asarray(phi, dtype=np.float64) - self.feature_mean_) / self.feature_scale_

    def unary(self, phi, W=None) -> np.ndarray:
        """Log-potentials of every state for standardised features ``phi`` (n, F): (n, S)."""
        WA, WO, WAO, _, _ = W if W is not None else self.weights_
        a, o = self.states_[:, 0], self.states_[:, 1]
        return (phi @ WA.T)[:, a] + (phi @ WO.T)[:, o] + WAO[a, o][None, :]

    def pairwise(self, W=None) -> np.ndarray:
        """Temporal log-potentials ``(S, S)``: row = previous state, column = next (Eq. 6.5)."""
        _, _, _, TA, TO = W if W is not None else self.weights_
        a, o = self.states_[:, 0], self.states_[:, 1]
        return TA[a][:, a] + TO[o][:, o]

    def _viterbi(self, U, P):
        n, S = U.shape
        score = U[0].copy()
        back = np.zeros((n, S), dtype=np.int64)
        for t in range(1, n):
            cand = score[:, None] + P
            back[t] = np.argmax(cand, axis=0)
            score = cand[back[t], np.arange(S)] + U[t]
        path = np.empty(n, dtype=np.int64)
        path[-1] = int(np.argmax(score))
        for t in range(n - 1, 0, -1):
            path[t - 1] = back[t, path[t]]
        return path

    def _psi(self, phi, path):
        """Joint feature map as weight-shaped arrays."""
        a, o = self.states_[path, 0], self.states_[path, 1]
        WA = np.zeros((self.n_sub_activities, phi.shape[1]))
        WO = np.zeros((self.n_affordances, phi.shape[1]))
        np.add.at(WA, a, phi)
        np.add.at(WO, o, phi)
        WAO = np.zeros((self.n_sub_activities, self.n_affordances))
        np.add.at(WAO, (a, o), 1.0)
        TA = np.zeros((self.n_sub_activities,) * 2)
        TO = np.zeros((self.n_affordances,) * 2)
        np.add.at(TA, (a[:-1], a[1:]), 1.0)
        np.add.at(TO, (o[:-1], o[1:]), 1.0)
        return [WA, WO, WAO, TA, TO]

    # -------------------------------------------------------------- learning
    def fit(self, sequences):
        """Learn from labelled sequences.

        Parameters
        ----------
        sequences : list of (phi, sub_activities, affordances)
            ``phi`` (n, F) float segment features, labels (n,) int.

        Returns
        -------
        self
        """
        if not sequences:
            raise ValueError("sequences: expected at least one labelled sequence")
        if self.history_order not in (1, 2):
            raise ValueError(f"history_order: expected 1 or 2, got {self.history_order!r}")
        if not (np.isfinite(self.C) and self.C > 0):
            raise ValueError(f"C: expected a finite float > 0, got {self.C!r}")
        if not isinstance(self.n_epochs, (int, np.integer)) or self.n_epochs < 1:
            raise ValueError(f"n_epochs: expected int >= 1, got {self.n_epochs!r}")
        F = None
        for phi, a, o in sequences:
            phi = np.asarray(phi)
            if phi.ndim != 2 or len(phi) != len(a) or len(a) != len(o) or len(a) == 0:
                raise ValueError(f"sequences: expected (phi (n, F), a (n,), o (n,)), got shapes "
                                 f"{phi.shape}, {np.shape(a)}, {np.shape(o)}")
            if F is not None and phi.shape[1] != F:
                raise ValueError("sequences: all phi must have the same number of features")
            F = phi.shape[1]
            if not np.all(np.isfinite(phi)):
                raise ValueError("sequences: phi contains NaN or inf")
            if not (np.issubdtype(np.asarray(a).dtype, np.integer)
                    and np.issubdtype(np.asarray(o).dtype, np.integer)):
                raise ValueError(f"sequences: expected integer labels, got "
                                 f"{np.asarray(a).dtype} and {np.asarray(o).dtype}")
            if np.max(a) >= self.n_sub_activities or np.max(o) >= self.n_affordances \
                    or np.min(a) < 0 or np.min(o) < 0:
                raise ValueError("sequences: label index out of range")
        rng = np.random.default_rng(self.random_state)
        allphi = np.concatenate([np.asarray(p, float) for p, _, _ in sequences])
        self.feature_mean_ = allphi.mean(axis=0)
        sc = allphi.std(axis=0)
        self.feature_scale_ = np.where(sc > 1e-12, sc, 1.0)
        pairs = sorted({(int(x), int(y)) for _, a, o in sequences for x, y in zip(a, o)})
        self.states_ = np.asarray(pairs, dtype=np.int64)
        index = {p: i for i, p in enumerate(pairs)}
        data = []
        for phi, a, o in sequences:
            data.append((self._standardise(phi), np.array([index[(int(x), int(y))]
                                                           for x, y in zip(a, o)])))
        n = len(data)
        lam = 1.0 / (self.C * n)
        W = [np.zeros((self.n_sub_activities, F)), np.zeros((self.n_affordances, F)),
             np.zeros((self.n_sub_activities, self.n_affordances)),
             np.zeros((self.n_sub_activities,) * 2), np.zeros((self.n_affordances,) * 2)]
        avg = [np.zeros_like(w) for w in W]
        sa, so = self.states_[:, 0], self.states_[:, 1]
        step = 0
        for _ in range(int(self.n_epochs)):
            for i in rng.permutation(n):
                step += 1
                phi, y = data[i]
                loss = 0.5 * ((sa[None, :] != sa[y][:, None]).astype(float)
                              + (so[None, :] != so[y][:, None]).astype(float))
                yhat = self._viterbi(self.unary(phi, W) + loss, self.pairwise(W))
                eta = 1.0 / (lam * (step + 10 * n))
                gt, gh = self._psi(phi, y), self._psi(phi, yhat)
                for k in range(5):
                    W[k] *= (1.0 - eta * lam)
                    W[k] += eta * (gt[k] - gh[k]) / len(y)
                    avg[k] += W[k]
        self.weights_ = [a / step for a in avg]
        self.n_features_in_ = F
        self._fit_next(data, lam, rng)
        return self

    @property
    def start_state(self) -> int:
        """Index standing for "no previous segment" in ``prev_state`` arguments."""
        return len(self.states_)

    def _fit_next(self, data, lam, rng):
        """Max-margin next-state model (multiclass hinge with Hamming-style margin)."""
        S, F = len(self.states_), data[0][0].shape[1]
        start = S
        # (features of t, state of t - 1 or start, state of t, state of t + 1)
        transitions = [(phi[t], y[t - 1] if t > 0 else start, y[t], y[t + 1])
                       for phi, y in data for t in range(len(y) - 1)]
        second = self.history_order == 2
        self.pair_index_ = {}
        if second:
            for _, sp, s0, _ in transitions:
                self.pair_index_.setdefault((int(sp), int(s0)), len(self.pair_index_))
        # pair_table_[prev, current]: row of P, -1 for pairs never seen in training
        self.pair_table_ = np.full((S + 1, S), -1, dtype=np.int64)
        for (sp, s0), k in self.pair_index_.items():
            self.pair_table_[sp, s0] = k
        N = np.zeros((S, S))
        V = np.zeros((S, F))
        M = np.zeros((S + 1, S))
        P = np.zeros((len(self.pair_index_), S))
        W = [N, V, M, P]
        avg = [np.zeros_like(w) for w in W]
        sa, so = self.states_[:, 0], self.states_[:, 1]
        if not transitions:
            self.next_weights_ = (N, V)
            self.history_weights_ = (M, P)
            return
        lam_n = lam * len(data) / len(transitions)
        step = 0
        for _ in range(int(self.n_epochs)):
            for i in rng.permutation(len(transitions)):
                step += 1
                phi, sp, s0, s1 = transitions[i]
                pk = self.pair_index_.get((int(sp), int(s0)))
                loss = 0.5 * ((sa != sa[s1]).astype(float) + (so != so[s1]).astype(float))
                score = N[s0] + V @ phi + loss
                if second:
                    score = score + M[sp] + P[pk]
                yhat = int(np.argmax(score))
                eta = 1.0 / (lam_n * (step + 10 * len(transitions)))
                for w in W:
                    w *= (1.0 - eta * lam_n)
                if yhat != s1:
                    N[s0, s1] += eta
                    N[s0, yhat] -= eta
                    V[s1] += eta * phi
                    V[yhat] -= eta * phi
                    if second:
                        M[sp, s1] += eta
                        M[sp, yhat] -= eta
                        P[pk, s1] += eta
                        P[pk, yhat] -= eta
                for a, w in zip(avg, W):
                    a += w
        self.next_weights_ = (avg[0] / step, avg[1] / step)
        self.history_weights_ = (avg[2] / step, avg[3] / step)

    # -------------------------------------------------------------- inference
    def _check_phi(self, phi, name="phi"):
        check_fitted(self, "weights_")
        return check_matrix(phi, name, self.n_features_in_, min_rows=1)

    def predict(self, phi) -> tuple:
        """MAP labels ``(sub_activities (n,), affordances (n,))`` of observed segments."""
        path = self.map_states(phi)
        return self.states_[path, 0], self.states_[path, 1]

    def map_states(self, phi) -> np.ndarray:
        """MAP state indices (rows of ``states_``) of observed segments, (n,) int."""
        return self._viterbi(self.unary(self._standardise(self._check_phi(phi))),
                             self.pairwise())

    def forward(self, phi) -> np.ndarray:
        """Filtered log-belief over the state of the last segment, (S,), normalised."""
        U = self.unary(self._standardise(self._check_phi(phi)))
        P = self.pairwise()
        alpha = U[0]
        for t in range(1, len(U)):
            alpha = logsumexp(alpha[:, None] + P, axis=0) + U[t]
        return alpha - logsumexp(alpha)

    def next_state_prior(self, log_belief, phi_last=None, prev_state=None) -> np.ndarray:
        """Log-weights of the next segment's state, (S,).

        Parameters
        ----------
        log_belief : (S,) float
            Log-belief over the current segment's state.
        phi_last : (F,) float or None
            The current segment's features.
        prev_state : int or None
            With ``history_order=2``: the (inferred) state of the segment before the current
            one, ``start_state`` if there is none; ``None`` leaves the history terms out.

        Returns
        -------
        (S,) float, unnormalised log-weights (rows of ``states_``)
        """
        check_fitted(self, "next_weights_")
        N, V = self.next_weights_
        log_belief = check_vector(log_belief, "log_belief", len(self.states_), finite=False)
        if np.any(np.isnan(log_belief)):
            raise ValueError("log_belief: contains NaN")
        score = log_belief[:, None] + N
        if self.history_order == 2 and prev_state is not None:
            M, P = self.history_weights_
            prev_state = int(prev_state)
            if not 0 <= prev_state <= self.start_state:
                raise ValueError(f"prev_state: expected 0..{self.start_state}, got {prev_state}")
            k = self.pair_table_[prev_state]
            rows = np.where(k[:, None] >= 0, P[np.maximum(k, 0)] if len(P) else 0.0, 0.0)
            score = score + M[prev_state][None, :] + rows
        if phi_last is not None:
            phi_last = check_vector(phi_last, "phi_last", self.n_features_in_)
            score = score + (V @ self._standardise(phi_last))[None, :]
        m = score.max(axis=0)
        return m + np.log(np.sum(np.exp(score - m), axis=0))

    def state_scores(self, phi_next) -> np.ndarray:
        """Unary log-potentials (n, S) of candidate next segments, features ``phi_next`` (n, F)."""
        return self.unary(self._standardise(self._check_phi(phi_next, "phi_next")))
