"""Closed-form eigen-analysis of many symmetric 3x3 matrices at once.

``numpy.linalg.eigh`` on a stack of 10^5 3x3 matrices costs about 100 ms on
this project's machines, most of a Kinect frame's budget. The trigonometric
solution of the characteristic cubic (O. K. Smith, "Eigenvalues of a
symmetric 3x3 matrix", Comm. ACM 4(4), 1961) is a handful of vectorised
array operations instead. The eigenvector of the smallest eigenvalue, the
surface normal of a covariance matrix, is the largest cross product of two
rows of ``C - lambda_min I``.
"""
from __future__ import annotations

import numpy as np


def _check_stack(cov) -> np.ndarray:
    cov = np.asarray(cov, dtype=np.float64)
    if cov.ndim < 2 or cov.shape[-2:] != (3, 3):
        raise ValueError(f'cov: expected (..., 3, 3) symmetric matrices, got shape {cov.shape}')
    return cov


def symmetric_eigenvalues(cov) -> np.ndarray:
    """Eigenvalues of symmetric 3x3 matrices, in descending order.

    Parameters
    ----------
    cov : (..., 3, 3) float
        Symmetric matrices (only the upper triangle is read). For a
        covariance of points in metres the eigenvalues are in square metres.

    Returns
    -------
    (..., 3) float64
        ``lambda_0 >= lambda_1 >= lambda_2``. NaN where the input has NaN.
    """
    cov = _check_stack(cov)
    lam0, lam1, lam2 = eigenvalue_components(cov[..., 0, 0], cov[..., 0, 1], cov[..., 0, 2],
                                             cov[..., 1, 1], cov[..., 1, 2], cov[..., 2, 2])
    return np.stack([lam0, lam1, lam2], axis=-1)


def eigenvalue_components(a00, a01, a02, a11, a12, a22):
    """Descending eigenvalues of symmetric 3x3 matrices given as six entry arrays.

    Parameters
    ----------
    a00, a01, a02, a11, a12, a22 : (...) float64
        The upper triangle of each matrix.

    Returns
    -------
    lam0, lam1, lam2 : (...) float64
        ``lam0 >= lam1 >= lam2``.
    """
    q = (a00 + a11 + a22) / 3.0
    p1 = a01 * a01 + a02 * a02 + a12 * a12
    d0, d1, d2 = a00 - q, a11 - q, a22 - q
    p2 = d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * p1
    p = np.sqrt(p2 / 6.0)
    with np.errstate(divide='ignore', invalid='ignore'):
        inv_p = np.where(p > 0.0, 1.0 / p, 0.0)
    b00, b11, b22 = d0 * inv_p, d1 * inv_p, d2 * inv_p
    b01, b02, b12 = a01 * inv_p, a02 * inv_p, a12 * inv_p
    det_b = (b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02)
             + b02 * (b01 * b12 - b11 * b02))
    r = np.clip(det_b / 2.0, -1.0, 1.0)
    phi = np.arccos(r) / 3.0
    lam0 = q + 2.0 * p * np.cos(phi)
    lam2 = q + 2.0 * p * np.cos(phi + 2.0 * np.pi / 3.0)
    lam1 = 3.0 * q - lam0 - lam2
    return lam0, lam1, lam2


def eigenvector_of(cov, eigenvalue) -> np.ndarray:
    """Unit eigenvector of symmetric 3x3 matrices for a given eigenvalue.

    Parameters
    ----------
    cov : (..., 3, 3) float
        Symmetric matrices (only the upper triangle is read).
    eigenvalue : (...,) float
        One eigenvalue of each matrix, e.g. a column of
        :func:`symmetric_eigenvalues`.

    Returns
    -------
    (..., 3) float64
        Unit vectors, sign arbitrary. For a repeated eigenvalue any vector of
        its eigenspace may be returned; for a matrix equal to
        ``eigenvalue * I`` the z axis is returned.
    """
    cov = _check_stack(cov)
    eigenvalue = np.asarray(eigenvalue, dtype=np.float64)
    if eigenvalue.shape != cov.shape[:-2]:
        raise ValueError(f'eigenvalue: expected shape {cov.shape[:-2]}, got {eigenvalue.shape}')
    vx, vy, vz = eigenvector_components(
        cov[..., 0, 0], cov[..., 0, 1], cov[..., 0, 2],
        cov[..., 1, 1], cov[..., 1, 2], cov[..., 2, 2], eigenvalue)
    return np.stack([vx, vy, vz], axis=-1)


def eigenvector_components(a00, a01, a02, a11, a12, a22, lam):
    """Unit eigenvector of ``lam`` for matrices given as six entry arrays.

    Several times faster than :func:`eigenvector_of` on a (n, 3, 3) stack.

    Parameters
    ----------
    a00, a01, a02, a11, a12, a22 : (...) float64
        The upper triangle of each matrix.
    lam : (...) float64
        An eigenvalue of each matrix.

    Returns
    -------
    vx, vy, vz : (...) float64
        Components of the unit eigenvector (sign arbitrary).
    """
    m00, m11, m22 = a00 - lam, a11 - lam, a22 - lam
    # Rows r0 = (m00, a01, a02), r1 = (a01, m11, a12), r2 = (a02, a12, m22).
    c01x, c01y, c01z = a01 * a12 - a02 * m11, a02 * a01 - m00 * a12, m00 * m11 - a01 * a01
    c02x, c02y, c02z = a01 * m22 - a02 * a12, a02 * a02 - m00 * m22, m00 * a12 - a01 * a02
    c12x, c12y, c12z = m11 * m22 - a12 * a12, a12 * a02 - a01 * m22, a01 * a12 - m11 * a02
    n01 = c01x * c01x + c01y * c01y + c01z * c01z
    n02 = c02x * c02x + c02y * c02y + c02z * c02z
    n12 = c12x * c12x + c12y * c12y + c12z * c12z
    use01 = (n01 >= n02) & (n01 >= n12)
    use02 = ~use01 & (n02 >= n12)
    vx = np.where(use01, c01x, np.where(use02, c02x, c12x))
    vy = np.where(use01, c01y, np.where(use02, c02y, c12y))
    vz = np.where(use01, c01z, np.where(use02, c02z, c12z))
    norm2 = np.maximum(np.maximum(n01, n02), n12)
    scale = np.maximum.reduce([np.abs(m00), np.abs(m11), np.abs(m22),
                               np.abs(a01), np.abs(a02), np.abs(a12)])
    degenerate = ~(norm2 > 1e-24 * scale ** 4)
    if np.any(degenerate):
        # Rank <= 1: the eigenspace is the plane orthogonal to the largest
        # row (or everything, for a zero matrix); take any vector in it.
        rows = np.stack([np.stack([m00, a01, a02], -1), np.stack([a01, m11, a12], -1),
                         np.stack([a02, a12, m22], -1)], -2)[degenerate]
        big = rows[np.arange(len(rows)), np.argmax(np.linalg.norm(rows, axis=-1), axis=-1)]
        helper = np.where((np.abs(big[:, 0]) < 0.9)[:, None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
        alt = np.cross(big, helper)
        zero = np.linalg.norm(alt, axis=-1) < 1e-300
        alt[zero] = (0.0, 0.0, 1.0)
        vx, vy, vz = vx.copy(), vy.copy(), vz.copy()
        vx[degenerate], vy[degenerate], vz[degenerate] = alt[:, 0], alt[:, 1], alt[:, 2]
        norm2 = np.where(degenerate, 0.0, norm2)
        norm2[degenerate] = np.einsum('ij,ij->i', alt, alt)
    with np.errstate(invalid='ignore', divide='ignore'):
        inv = 1.0 / np.sqrt(norm2)
    return vx * inv, vy * inv, vz * inv


def principal_axes(cov) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues and a right-handed eigenvector frame of symmetric 3x3 matrices.

    Parameters
    ----------
    cov : (..., 3, 3) float
        Symmetric matrices.

    Returns
    -------
    eigenvalues : (..., 3) float64
        Descending.
    axes : (..., 3, 3) float64
        Rotation matrices whose columns are the unit eigenvectors of
        ``eigenvalues[..., 0]``, ``[..., 1]`` and ``[..., 2]``;
        ``axes[..., :, 2] = axes[..., :, 0] x axes[..., :, 1]``.
    """
    cov = _check_stack(cov)
    lam = symmetric_eigenvalues(cov)
    e2 = eigenvector_of(cov, lam[..., 2])
    e0 = eigenvector_of(cov, lam[..., 0])
    # Make e0 exactly orthogonal to e2 (they are, up to rounding, unless the
    # eigenvalues coincide and eigenvector_of picked an arbitrary member).
    e0 = e0 - np.einsum('...i,...i->...', e0, e2)[..., None] * e2
    e0_norm = np.linalg.norm(e0, axis=-1)
    bad = ~(e0_norm > 1e-9)
    if np.any(bad):
        helper = np.where((np.abs(e2[..., 0]) < 0.9)[..., None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
        alt = np.cross(e2, helper)
        e0 = np.where(bad[..., None], alt, e0)
        e0_norm = np.linalg.norm(e0, axis=-1)
    e0 = e0 / e0_norm[..., None]
    e1 = np.cross(e2, e0)
    axes = np.stack([e0, e1, e2], axis=-1)
    return lam, axes
