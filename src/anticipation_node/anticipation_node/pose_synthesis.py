"""Poses that reach a hand target: simple IK and the GPLVM objective of Eq. 6.8/6.9.

Sec. 6.2.4: "we start with a simple IK solution h0, and use the inverse mapping function
g(h) = x ... to compute its corresponding x0 ... the new objective becomes a function of h only",

    argmin_h  D/2 ln sigma^2(g(h)) + 1/2 ||g(h)||^2 + lambda ||l* - l(h)||^2        (Eq. 6.9)

solved with L-BFGS. ``l(h)`` is the torso-relative hand position, a slice of ``h``.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import minimize

from .skeleton import RIGHT_ARM

__all__ = ["two_link_ik", "ik_pose", "synthesize_pose", "eq69_objective"]


def two_link_ik(shoulder, elbow, hand, target) -> tuple:
    """Move a two-bone arm so that the hand reaches ``target`` as closely as bone lengths allow.

    The elbow stays in the plane spanned by the shoulder, the target and the current elbow,
    so the arm bends the way it bent before. All arguments are (3,) metres.

    Returns
    -------
    elbow, hand : (3,) float64, metres
    """
    s, e, w, t = (np.asarray(v, dtype=np.float64) for v in (shoulder, elbow, hand, target))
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
    """
    h0 = np.array(h, dtype=np.float64)
    sh, el, ha = arm
    e, w = two_link_ik(h0[sh], h0[el], h0[ha], target)
    h0[el], h0[ha] = e, w
    return h0


def eq69_objective(h, model, target, hand, lam):
    """Value and gradient of Eq. 6.9 for one configuration ``h`` (D,)."""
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
    h0 = ik_pose(h_start, target)
    res = minimize(eq69_objective, h0, args=(model, target, hand, lam), jac=True,
                   method="L-BFGS-B", options={"maxiter": int(max_iter)})
    h = res.x
    return h, model.transform_and_jacobian(h)[0]
