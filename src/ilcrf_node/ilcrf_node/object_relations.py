"""Object-object potentials psi^oo (Eq. 3.6, 4.10) learned from co-occurrence (Sec. 4.2.3).

For an ordered pair of classes (a, b) the potential of placing an object of
class a, given an object j of class b, is a Gaussian of a's location in j's
frame (j at the origin, facing +x) and a Gaussian of the wrapped yaw
difference.  The thesis models "a multi-variate Gaussian distribution of the
location and orientation difference"; we keep location and orientation as two
independent blocks so that, like the affordances, the potential factors into a
location part and an orientation part.

The structure E_Y (which class pairs are linked) comes from co-occurrence in
the training arrangements: (a, b) is an edge when b is present in at least
``min_cooccurrence`` of the arrangements that contain a, with at least
``min_pairs`` observed pairs.  Each object of class a is paired with the
nearest object of class b in the same arrangement; at inference the potential
uses, likewise, the best-fitting instance of b (max over instances).
"""

from __future__ import annotations

import numpy as np

from .affordance import wrap_angle


def relative_to(points, ref_pos, ref_yaw):
    """Points expressed in reference frames: (..., m, 3) for points (..., 3), refs (m, 3), (m,)."""
    points = np.asarray(points, dtype=np.float64)[..., None, :]
    rel = points - ref_pos
    c, s = np.cos(ref_yaw), np.sin(ref_yaw)
    return np.stack([c * rel[..., 0] + s * rel[..., 1], -s * rel[..., 0] + c * rel[..., 1],
                     rel[..., 2]], axis=-1)


class ObjectRelations:
    """Gaussian object-object potentials between class pairs.

    Parameters
    ----------
    min_cooccurrence : float in (0, 1]
        Fraction of a's arrangements that must contain b for an edge (a, b).
    min_pairs : int
        Smallest number of observed (a, b) pairs for an edge.
    location_floor : float, metres
        Standard deviation added in quadrature to every location axis.
    yaw_floor : float, radians
        Smallest standard deviation of the yaw difference.
    max_neighbours : int or None
        Keep at most this many edges per class, those of smallest location
        spread (a sparse E_Y); None keeps every co-occurring pair.  The default
        3 was chosen on development rooms (generator layout seeds 50-54), never
        on the rooms of the reported evaluation.

    Attributes
    ----------
    classes_ : tuple of str
    edge_ : (C, C) bool
        ``edge_[a, b]``: class a is linked to class b.
    mean_ : (C, C, 3) float64, metres
    cov_ : (C, C, 3, 3) float64, square metres
    yaw_mean_, yaw_std_ : (C, C) float64, radians
    """

    def __init__(self, min_cooccurrence=0.5, min_pairs=3, location_floor=0.05, yaw_floor=0.1,
                 max_neighbours=3):
        self.min_cooccurrence = min_cooccurrence
        self.min_pairs = min_pairs
        self.location_floor = location_floor
        self.yaw_floor = yaw_floor
        self.max_neighbours = max_neighbours

    def fit(self, arrangements, classes):
        """Learn edges and Gaussians from labelled arrangements.

        Parameters
        ----------
        arrangements : sequence of Arrangement
        classes : sequence of str
            The class vocabulary (objects of other classes are ignored).

        Returns
        -------
        self
        """
        if not 0 < self.min_cooccurrence <= 1:
            raise ValueError(f'min_cooccurrence: expected a fraction in (0, 1], '
                             f'got {self.min_cooccurrence!r}')
        self.classes_ = tuple(classes)
        index = {c: i for i, c in enumerate(self.classes_)}
        n_cls = len(self.classes_)
        present = np.zeros(n_cls)
        together = np.zeros((n_cls, n_cls))
        samples = [[[] for _ in range(n_cls)] for _ in range(n_cls)]
        for arr in arrangements:
            cls = np.array([index.get(c, -1) for c in arr.classes])
            here = np.unique(cls[cls >= 0])
            present[here] += 1
            together[np.ix_(here, here)] += 1
            for a in here:
                for b in here:
                    idx_a = np.flatnonzero(cls == a)
                    idx_b = np.flatnonzero(cls == b)
                    for i in idx_a:
                        others = idx_b[idx_b != i]
                        if others.size == 0:
                            continue
                        j = others[np.argmin(np.linalg.norm(
                            arr.positions[others] - arr.positions[i], axis=1))]
                        rel = relative_to(arr.positions[i], arr.positions[j][None],
                                          arr.yaws[j][None])[0]
                        samples[a][b].append(np.append(rel, wrap_angle(arr.yaws[i] - arr.yaws[j])))
        self.edge_ = np.zeros((n_cls, n_cls), dtype=bool)
        self.mean_ = np.zeros((n_cls, n_cls, 3))
        self.cov_ = np.tile(np.eye(3), (n_cls, n_cls, 1, 1))
        self.yaw_mean_ = np.zeros((n_cls, n_cls))
        self.yaw_std_ = np.full((n_cls, n_cls), np.pi)
        floor = self.location_floor ** 2 * np.eye(3)
        for a in range(n_cls):
            for b in range(n_cls):
                obs = np.asarray(samples[a][b]).reshape(-1, 4)
                if len(obs) < max(self.min_pairs, 2) or present[a] == 0:
                    continue
                if together[a, b] / present[a] < self.min_cooccurrence:
                    continue
                self.edge_[a, b] = True
                self.mean_[a, b] = obs[:, :3].mean(0)
                self.cov_[a, b] = np.cov(obs[:, :3].T) + floor
                mean_yaw = np.angle(np.exp(1j * obs[:, 3]).mean())
                self.yaw_mean_[a, b] = mean_yaw
                self.yaw_std_[a, b] = max(np.sqrt(np.mean(wrap_angle(obs[:, 3] - mean_yaw) ** 2)),
                                          self.yaw_floor)
        if self.max_neighbours is not None:
            spread = np.where(self.edge_, np.cbrt(np.linalg.det(self.cov_)), np.inf)
            for a in range(n_cls):
                order = np.argsort(spread[a], kind='stable')
                self.edge_[a, order[self.max_neighbours:]] = False
        self._cache()
        return self

    def _cache(self):
        self.inv_cov_ = np.linalg.inv(self.cov_)
        # W with W^T W = inv(cov): the transposed Cholesky factor of the precision
        self.white_ = np.swapaxes(np.linalg.cholesky(self.inv_cov_), -1, -2)
        self.log_norm_ = -0.5 * (np.linalg.slogdet(self.cov_)[1] + 3 * np.log(2 * np.pi))

    def location_spread(self):
        """(C, C) float64: det(cov)^(1/3), metres squared, the 'variance' of an edge."""
        return np.cbrt(np.linalg.det(self.cov_))

    def log_location(self, a, points, ref_class, ref_pos, ref_yaw):
        """log psi^oo location part for points of class ``a`` given reference objects.

        Parameters
        ----------
        a : int
            Class index of the object being placed.
        points : (c, 3) float64, metres
            Candidate locations.
        ref_class : (m,) int
        ref_pos : (m, 3) float64, metres
        ref_yaw : (m,) float64, radians

        Returns
        -------
        total : (c,) float64
            Sum over linked reference classes of the best instance's log-density.
        best : (c, m) bool
            Which reference instance is the best one of its class at each point.
        """
        points = np.asarray(points, dtype=np.float64)
        total = np.zeros(len(points))
        best = np.zeros((len(points), len(ref_class)), dtype=bool)
        if len(ref_class) == 0:
            return total, best
        ref_class = np.asarray(ref_class)
        linked = self.edge_[a, ref_class]
        if not linked.any():
            return total, best
        cls = ref_class[linked]
        # whitened residual W (R_j^T (p - p_j) - mu) as one affine map per reference, so that
        # every candidate and every reference is a single matrix product
        c, s = np.cos(ref_yaw[linked]), np.sin(ref_yaw[linked])
        rot_t = np.zeros((len(cls), 3, 3))
        rot_t[:, 0, 0], rot_t[:, 0, 1], rot_t[:, 1, 0], rot_t[:, 1, 1] = c, s, -s, c
        rot_t[:, 2, 2] = 1.0
        white = self.white_[a, cls]                              # (m', 3, 3)
        maps = white @ rot_t                                     # (m', 3, 3)
        offset = np.einsum('mij,mj->mi', maps, ref_pos[linked]) \
            + np.einsum('mij,mj->mi', white, self.mean_[a, cls])
        y = (points @ maps.transpose(2, 0, 1).reshape(3, -1)).reshape(len(points), len(cls), 3)
        maha = ((y - offset) ** 2).sum(-1)
        logp = self.log_norm_[a, cls] - 0.5 * maha
        cols = np.flatnonzero(linked)
        for b in np.unique(cls):
            sel = np.flatnonzero(cls == b)
            arg = np.argmax(logp[:, sel], axis=1)
            total += logp[np.arange(len(points)), sel[arg]]
            best[np.arange(len(points)), cols[sel[arg]]] = True
        return total, best

    def log_orientation(self, a, yaws, ref_class, ref_yaw):
        """log psi^oo orientation part, (b, m) for yaw bins ``(b,)`` and references ``(m,)``.

        Entries of unlinked references are zero.
        """
        ref_class = np.asarray(ref_class)
        out = np.zeros((len(yaws), len(ref_class)))
        if len(ref_class) == 0:
            return out
        linked = self.edge_[a, ref_class]
        mu = self.yaw_mean_[a, ref_class]
        sd = self.yaw_std_[a, ref_class]
        diff = wrap_angle(np.asarray(yaws)[:, None] - ref_yaw[None, :] - mu)
        out[:, linked] = (-0.5 * (diff / sd) ** 2 - np.log(sd * np.sqrt(2 * np.pi)))[:, linked]
        return out

    def to_arrays(self):
        return {'oo_edge': self.edge_, 'oo_mean': self.mean_, 'oo_cov': self.cov_,
                'oo_yaw_mean': self.yaw_mean_, 'oo_yaw_std': self.yaw_std_}

    @classmethod
    def from_arrays(cls, classes, arrays):
        rel = cls()
        rel.classes_ = tuple(classes)
        rel.edge_ = np.asarray(arrays['oo_edge'], dtype=bool)
        rel.mean_ = np.asarray(arrays['oo_mean'], dtype=np.float64)
        rel.cov_ = np.asarray(arrays['oo_cov'], dtype=np.float64)
        rel.yaw_mean_ = np.asarray(arrays['oo_yaw_mean'], dtype=np.float64)
        rel.yaw_std_ = np.asarray(arrays['oo_yaw_std'], dtype=np.float64)
        rel._cache()
        return rel
