"""Poses that reach a hand target: simple IK and the GPLVM objective of Eq. 6.8/6.9.

Sec. 6.2.4: "we start with a simple IK solution h0, and use the inverse mapping function
g(h) = x ... to compute its corresponding x0 ... the new objective becomes a function of h only",

    argmin_h  D/2 ln sigma^2(g(h)) + 1/2 ||g(h)||^2 + lambda ||l* - l(h)||^2        (Eq. 6.9)

solved with L-BFGS. ``l(h)`` is the torso-relative hand position, a slice of ``h``.

Anticipation solves many such poses at once (every sampled future, at every keyframe), so
``synthesize_poses`` runs one independent L-BFGS per pose in lockstep on a vectorised objective
(``batch_lbfgs``): the objective of a batch is a sum of per-pose terms, each pose keeps its own
curvature memory, step length and stopping test, so each row is the per-pose solve; only the
Python overhead per iteration is shared.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import minimize

from .checks import check_matrix, check_vector
from .skeleton import D_POSE, NON_ROOT, N_JOINTS, RIGHT_ARM

__all__ = ["BONES", "bone_lengths", "two_link_ik", "ik_pose", "synthesize_pose",
           "synthesize_poses", "eq69_objective", "eq69_objective_batch", "batch_lbfgs"]

#: Bones of the 15-joint skeleton, (parent, child) joint indices (CAD-120 / SkeletonFrame order).
BONES = ((0, 1), (1, 2), (1, 3), (3, 4), (4, 11), (1, 5), (5, 6), (6, 12), (2, 7), (7, 8),
         (8, 13), (2, 9), (9, 10), (10, 14))
_PARENT = np.array([b[0] for b in BONES])
_CHILD = np.array([b[1] for b in BONES])
_PARENT.setflags(write=False)   # module-level tables: read-only, not state
_CHILD.setflags(write=False)


def _bones(H):
    """Bone vectors (B, 14, 3) of torso-relative configurations ``H`` (B, 42), metres."""
    J = np.zeros((len(H), N_JOINTS, 3))
    J[:, list(NON_ROOT)] = np.asarray(H, dtype=np.float64).reshape(len(H), -1, 3)
    return J[:, _CHILD] - J[:, _PARENT]


def bone_lengths(H) -> np.ndarray:
    """Lengths (B, 14) of the ``BONES`` of configurations ``H`` (B, 42) or (42,), metres."""
    H = check_matrix(np.atleast_2d(H), "H", D_POSE, units="metres")
    return np.linalg.norm(_bones(H), axis=2)


def _bone_penalty(H, lengths, lam):
    """``lam sum_b (|bone_b(h)| - length_b)^2`` per row (B,) and its gradient (B, 42)."""
    d = _bones(H)
    n = np.linalg.norm(d, axis=2)
    dev = n - lengths
    g = (2.0 * lam * dev / np.maximum(n, 1e-12))[..., None] * d            # (B, 14, 3)
    GJ = np.zeros((len(H), N_JOINTS, 3))
    np.add.at(GJ, (slice(None), _CHILD), g)
    np.add.at(GJ, (slice(None), _PARENT), -g)
    return lam * np.sum(dev * dev, axis=1), GJ[:, list(NON_ROOT)].reshape(len(H), -1)


def two_link_ik(shoulder, elbow, hand, target) -> tuple:
    """Move a two-bone arm so that the hand reaches ``target`` as closely as bone lengths allow.

    The elbow stays in the plane spanned by the shoulder, the target and the current elbow,
    so the arm bends the way it bent before. All arguments are (3,) metres.

    Returns
    -------
    elbow, hand : (3,) float64, metres
    """
    s, e, w, t = (check_vector(v, name, 3, units="metres")
                  for v, name in ((shoulder, "shoulder"), (elbow, "elbow"), (hand, "hand"),
                                  (target, "target")))
    l1, l2 = np.linalg.norm(e - s), np.linalg.norm(w - e)
    d = t - s
    dist = np.linalg.norm(d)
    if dist < 1e-9 or l1 < 1e-9 or l2 < 1e-9:
        return e.copy(), w.copy()
    u = d / dist
    r = np.clip(dist, abs(l1 - l2) + 1e-6, l1 + l2 - 1e-6)
    new_hand = s + r * u
    # law of cosines: distance along u to the elbow's projection, and its offset
    a = (l1 ** 2 - l2 ** 2 + r ** 2) / (2 * r)
    off = np.sqrt(max(l1 ** 2 - a ** 2, 0.0))
    perp = (e - s) - np.dot(e - s, u) * u
    n = np.linalg.norm(perp)
    if n < 1e-9:
        perp = np.cross(u, [0.0, 0.0, 1.0])
        if np.linalg.norm(perp) < 1e-9:
            perp = np.cross(u, [0.0, 1.0, 0.0])
        n = np.linalg.norm(perp)
    new_elbow = s + a * u + off * perp / n
    return new_elbow, new_hand


def ik_pose(h, target, arm=RIGHT_ARM) -> np.ndarray:
    """The simple IK solution ``h0``: ``h`` with the arm moved toward the torso-relative target.

    Parameters
    ----------
    h : (D,) float, metres (torso-relative configuration)
    target : (3,) float, metres, torso-relative hand target
    arm : tuple of three slices (shoulder, elbow, hand) into ``h``

    Returns
    -------
    (D,) float64, metres
    """
    h0 = np.array(h, dtype=np.float64)
    if h0.ndim != 1 or any(a.stop > len(h0) for a in arm):
        raise ValueError(f"h: expected a (D,) configuration in metres holding the arm's joints "
                         f"(D >= {max(a.stop for a in arm)}), got shape {h0.shape}")
    sh, el, ha = arm
    e, w = two_link_ik(h0[sh], h0[el], h0[ha], target)
    h0[el], h0[ha] = e, w
    return h0


def eq69_objective(h, model, target, hand, lam):
    """Value and gradient (D,) of Eq. 6.9 for one configuration ``h`` (D,), metres.

    ``model`` has ``transform_and_jacobian`` and ``variance_and_grad`` (GPLVM, PPCA),
    ``target`` (3,) metres is ``l*``, ``hand`` the slice of ``h`` holding ``l(h)``, ``lam``
    (1/m^2) the target weight. The inputs are not checked: this is the inner loop of L-BFGS,
    and :func:`synthesize_pose` checks them once.
    """
    x, J = model.transform_and_jacobian(h)
    var, gvar = model.variance_and_grad(x)
    D = h.shape[0]
    diff = h[hand] - target
    f = 0.5 * D * np.log(var) + 0.5 * x @ x + lam * diff @ diff
    gx = 0.5 * D * gvar / var + x
    g = gx @ J
    g[hand] += 2.0 * lam * diff
    return f, g


def synthesize_pose(model, h_start, target, hand=RIGHT_ARM[2], lam=2000.0, max_iter=30):
    """Solve Eq. 6.9 from the IK solution of ``h_start`` toward ``target``.

    Parameters
    ----------
    model : GPLVM or PPCA
        Anything with ``transform_and_jacobian`` and ``variance_and_grad``.
    h_start : (D,) float, metres
        Configuration to start from (the IK solution is computed from it).
    target : (3,) float, metres, torso-relative hand target ``l*``
    hand : slice of ``h`` holding ``l(h)``
    lam : float, 1/m^2
        Weight of the target term.
    max_iter : int
        L-BFGS iterations.

    Returns
    -------
    h : (D,) float64, metres
    x : (q,) float64, latent point ``g(h)``
    """
    target = np.asarray(target, dtype=np.float64)
    if target.shape != (3,) or not np.all(np.isfinite(target)):
        raise ValueError(f"target: expected finite (3,) metres, got {target.shape}")
    h_start = check_vector(h_start, "h_start", getattr(model, "n_features_in_", np.size(h_start)),
                           units="metres")
    h0 = ik_pose(h_start, target)
    res = minimize(eq69_objective, h0, args=(model, target, hand, lam), jac=True,
                   method="L-BFGS-B", options={"maxiter": int(max_iter)})
    h = res.x
    return h, model.transform_and_jacobian(h)[0]


def eq69_objective_batch(H, model, targets, hand, lam, lengths=None):
    """Eq. 6.9 for every row: values (B,) and gradients (B, D).

    Parameters
    ----------
    H : (B, D) float, metres, configurations
    model : GPLVM or PPCA (``transform_and_vjp_batch``, ``variance_and_grad_batch``)
    targets : (B, 3) float, metres, torso-relative hand targets
    hand : slice of ``h`` holding ``l(h)``
    lam : float, 1/m^2
    lengths : (B, 14) float or None, metres
        If given, the configuration must keep these bone lengths (``BONES``): the penalty
        ``lam sum_b (|bone_b(h)| - length_b)^2`` is added, with the same weight as the target.

    Returns
    -------
    f : (B,) float;  G : (B, D) float, 1/metres

    The inputs are not checked (the inner loop of :func:`batch_lbfgs`; :func:`synthesize_poses`
    checks them once).
    """
    X, vjp = model.transform_and_vjp_batch(H)
    var, gvar = model.variance_and_grad_batch(X)
    D = H.shape[1]
    diff = H[:, hand] - targets
    f = 0.5 * D * np.log(var) + 0.5 * np.sum(X * X, axis=1) + lam * np.sum(diff * diff, axis=1)
    G = vjp(0.5 * D * gvar / var[:, None] + X)
    G[:, hand] += 2.0 * lam * diff
    if lengths is not None:
        fb, gb = _bone_penalty(H, lengths, lam)
        f, G = f + fb, G + gb
    return f, G


def batch_lbfgs(fun, X0, max_iter=30, memory=10, gtol=1e-5, ftol=2.2e-9, max_backtrack=30):
    """Minimise ``B`` independent smooth problems with one L-BFGS per row, in lockstep.

    Each row has its own curvature pairs (two-loop recursion, Nocedal and Wright Alg. 7.4),
    backtracking Armijo line search and stopping test (projected-gradient ``gtol`` or relative
    decrease ``ftol``, as in L-BFGS-B); rows that have stopped are frozen.

    Parameters
    ----------
    fun : callable ``fun(X, rows) -> (f (b,), G (b, n))``
        Objective of the rows ``rows`` (int indices into the batch) at ``X`` (b, n).
    X0 : (B, n) float
    max_iter, memory, max_backtrack : int
    gtol, ftol : float

    Returns
    -------
    X : (B, n) float
    f : (B,) float
    """
    X = np.array(X0, dtype=np.float64)
    if X.ndim != 2:
        raise ValueError(f"X0: expected (B, n) float starting points, got shape {X.shape}")
    if isinstance(memory, bool) or not isinstance(memory, (int, np.integer)) or memory < 1:
        raise ValueError(f"memory: expected int >= 1 curvature pairs, got {memory!r}")
    B, n = X.shape
    every = np.arange(B)
    f, G = fun(X, every)
    S = np.zeros((memory, B, n))
    Y = np.zeros((memory, B, n))
    rho = np.zeros((memory, B))
    running = np.abs(G).max(axis=1) > gtol
    for it in range(int(max_iter)):
        if not running.any():
            break
        r = np.flatnonzero(running)
        q = G[r].copy()
        slots = [(it - 1 - j) % memory for j in range(min(it, memory))]   # newest first
        a = np.zeros((len(slots), len(r)))
        for j, sl in enumerate(slots):
            a[j] = rho[sl, r] * np.sum(S[sl, r] * q, axis=1)
            q -= a[j][:, None] * Y[sl, r]
        if slots:
            sy = np.sum(S[slots[0], r] * Y[slots[0], r], axis=1)
            yy = np.sum(Y[slots[0], r] ** 2, axis=1)
            scale = np.where((sy > 0) & (yy > 0), sy / np.where(yy > 0, yy, 1.0), 1.0)
        else:
            scale = 1.0 / np.maximum(np.linalg.norm(q, axis=1), 1.0)
        z = scale[:, None] * q
        for j, sl in reversed(list(enumerate(slots))):
            b = rho[sl, r] * np.sum(Y[sl, r] * z, axis=1)
            z += S[sl, r] * (a[j] - b)[:, None]
        d = -z
        slope = np.sum(G[r] * d, axis=1)
        bad = slope >= 0                      # not a descent direction: steepest descent
        d[bad] = -G[r][bad]
        slope[bad] = -np.sum(G[r][bad] ** 2, axis=1)
        step = np.ones(len(r))
        Xn, fn, Gn = X[r].copy(), f[r].copy(), G[r].copy()
        todo = np.arange(len(r))
        for _ in range(max_backtrack):
            if not todo.size:
                break
            Xt = X[r[todo]] + step[todo, None] * d[todo]
            ft, Gt = fun(Xt, r[todo])
            ok = np.isfinite(ft) & (ft <= f[r[todo]] + 1e-4 * step[todo] * slope[todo])
            Xn[todo[ok]], fn[todo[ok]], Gn[todo[ok]] = Xt[ok], ft[ok], Gt[ok]
            todo = todo[~ok]
            step[todo] *= 0.5
        sl = it % memory
        s_, y_ = Xn - X[r], Gn - G[r]
        sy = np.sum(s_ * y_, axis=1)
        good = sy > 1e-10
        S[sl, r], Y[sl, r] = s_, y_
        rho[sl, r] = np.where(good, 1.0 / np.where(good, sy, 1.0), 0.0)
        decrease = (f[r] - fn) / np.maximum(np.maximum(np.abs(f[r]), np.abs(fn)), 1.0)
        X[r], f[r], G[r] = Xn, fn, Gn
        stuck = todo                          # no acceptable step: at the solver's precision
        done = (np.abs(Gn).max(axis=1) <= gtol) | (decrease <= ftol)
        done[stuck] = True
        running[r[done]] = False
    return X, f


def synthesize_poses(model, H_start, targets, hand=RIGHT_ARM[2], lam=2000.0, max_iter=30,
                     lengths=None):
    """Solve Eq. 6.9 for many poses at once, each from the IK solution of its start row.

    The same problem as ``synthesize_pose`` row by row, solved by ``batch_lbfgs``.

    Parameters
    ----------
    model : GPLVM or PPCA
    H_start : (B, D) float, metres, configurations to start from
    targets : (B, 3) float, metres, torso-relative hand targets ``l*``
    hand : slice of ``h`` holding ``l(h)``
    lam : float, 1/m^2
    max_iter : int
        L-BFGS iterations per pose.
    lengths : (B, 14) float or None, metres
        Bone lengths each pose must keep (``eq69_objective_batch``); None: unconstrained.

    Returns
    -------
    H : (B, D) float64, metres
    X : (B, q) float64, latent points ``g(h)``
    """
    H_start = check_matrix(H_start, "H_start", getattr(model, "n_features_in_", None),
                           units="metres")
    targets = np.asarray(targets, dtype=np.float64)
    if targets.shape != (len(H_start), 3) or not np.all(np.isfinite(targets)):
        raise ValueError(f"targets: expected finite ({len(H_start)}, 3) metres, got "
                         f"{targets.shape}")
    if lengths is not None:
        lengths = np.asarray(lengths, dtype=np.float64)
        shapes = ((len(BONES),), (len(H_start), len(BONES)))
        if lengths.shape not in shapes or not np.all(np.isfinite(lengths)):
            raise ValueError(f"lengths: expected finite {shapes[0]} or {shapes[1]} metres, got "
                             f"shape {lengths.shape}")
        lengths = np.broadcast_to(lengths, (len(H_start), len(BONES)))
    H0 = np.stack([ik_pose(h, t) for h, t in zip(H_start, targets)])

    def fun(Hb, rows):
        return eq69_objective_batch(Hb, model, targets[rows], hand, lam,
                                    None if lengths is None else lengths[rows])

    H, _ = batch_lbfgs(fun, H0, max_iter=max_iter)
    return H, model.transform_and_vjp_batch(H)[0]
