"""Synthetic skeleton sequences built inside the tests (no data files)."""
import numpy as np

from anticipation_node.motion_library import RATE_HZ, to_uniform

# a standing T-ish skeleton, CAD-120 joint order, metres (x right, y up, z depth)
TEMPLATE = np.array([
    [0.0, 0.65, 0.0],    # head
    [0.0, 0.45, 0.0],    # neck
    [0.0, 0.20, 0.0],    # torso
    [-0.18, 0.42, 0.0],  # left shoulder
    [-0.25, 0.15, 0.0],  # left elbow
    [0.18, 0.42, 0.0],   # right shoulder
    [0.25, 0.15, 0.0],   # right elbow
    [-0.1, -0.05, 0.0],  # left hip
    [-0.1, -0.45, 0.0],  # left knee
    [0.1, -0.05, 0.0],   # right hip
    [0.1, -0.45, 0.0],   # right knee
    [-0.28, -0.10, 0.0], # left hand
    [0.28, -0.10, 0.0],  # right hand
    [-0.1, -0.85, 0.0],  # left foot
    [0.1, -0.85, 0.0],   # right foot
])


def arm_swing_sequence(seconds=20.0, period=4.0, phase=0.0, walk=0.0, seed=0, noise=0.005):
    """The right forearm swings up and down (elbow bends), optionally walking along x."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, seconds, 1.0 / RATE_HZ)
    J = np.repeat(TEMPLATE[None], len(t), axis=0).copy()
    ang = 1.2 * (0.5 - 0.5 * np.cos(2 * np.pi * t / period + phase))   # 0..1.2 rad
    el = TEMPLATE[6]
    fore = TEMPLATE[12] - el
    L = np.linalg.norm(fore)
    J[:, 12, 0] = el[0]
    J[:, 12, 1] = el[1] - L * np.cos(ang)
    J[:, 12, 2] = -L * np.sin(ang)
    J += np.array([walk, 0, 0]) * t[:, None, None]
    J += noise * rng.standard_normal(J.shape)
    return t, J


def uniform(seconds=20.0, group=0, **kw):
    t, J = arm_swing_sequence(seconds=seconds, **kw)
    return to_uniform(t + 1.0, J, group=group, label_spans=[(0, 1.0, 1.0 + seconds)])
