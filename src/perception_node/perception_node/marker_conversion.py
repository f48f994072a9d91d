"""Segments -> visualization_msgs/MarkerArray for RViz, and edges into a SegmentArray.

Part of the conversion layer (imports ROS messages); the algorithm modules
never import it.
"""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Point
from scene_interfaces.msg import SegmentArray, SegmentEdge
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray


def segment_colours(n: int) -> np.ndarray:
    """(n, 3) float RGB in [0, 1]: distinct, repeatable colours (golden-angle hues)."""
    hue = (np.arange(n) * 0.618033988749895) % 1.0
    h6 = hue * 6.0
    k = np.floor(h6).astype(int) % 6
    f = h6 - np.floor(h6)
    v, s = 0.95, 0.75
    p, q, t = v * (1 - s), v * (1 - s * f), v * (1 - s * (1 - f))
    table = np.stack([np.stack([np.full(n, v), t, np.full(n, p)], 1),
                      np.stack([q, np.full(n, v), np.full(n, p)], 1),
                      np.stack([np.full(n, p), np.full(n, v), t], 1),
                      np.stack([np.full(n, p), q, np.full(n, v)], 1),
                      np.stack([t, np.full(n, p), np.full(n, v)], 1),
                      np.stack([np.full(n, v), np.full(n, p), q], 1)], 0)
    return table[k, np.arange(n)]


def segments_to_markers(points, labels, header: Header, stride=4, point_size=0.01,
                        namespace='segments') -> MarkerArray:
    """One POINTS marker per segment, coloured by segment, after a DELETEALL.

    Parameters
    ----------
    points : (h, w, 3) or (n, 3) float, metres
    labels : (h, w) or (n,) int
        Segment ids, -1 for none.
    header : std_msgs/Header
        Frame and stamp of the markers.
    stride : int
        Draw every ``stride``-th point of each segment (RViz stays fluid).
    point_size : float, metres
    namespace : str

    Returns
    -------
    visualization_msgs/MarkerArray
    """
    flat = np.asarray(points, dtype=np.float32).reshape(-1, 3)
    lab = np.asarray(labels).ravel()
    out = MarkerArray()
    clear = Marker(header=header, ns=namespace, action=Marker.DELETEALL)
    out.markers.append(clear)
    n = int(lab.max(initial=-1)) + 1
    colours = segment_colours(n)
    keep = np.flatnonzero((lab >= 0) & np.isfinite(flat).all(axis=1))[::max(int(stride), 1)]
    order = np.argsort(lab[keep], kind='stable')
    keep = keep[order]
    bounds = np.searchsorted(lab[keep], np.arange(n + 1))
    for k in range(n):
        idx = keep[bounds[k]:bounds[k + 1]]
        if len(idx) == 0:
            continue
        m = Marker(header=header, ns=namespace, id=k, type=Marker.POINTS, action=Marker.ADD)
        m.pose.orientation.w = 1.0
        m.scale.x = m.scale.y = float(point_size)
        r, g, b = (float(c) for c in colours[k])
        m.color = ColorRGBA(r=r, g=g, b=b, a=1.0)
        m.points = [Point(x=float(x), y=float(y), z=float(z)) for x, y, z in flat[idx]]
        out.markers.append(m)
    return out


def add_edges(msg: SegmentArray, pairs, values, names) -> SegmentArray:
    """Fill ``msg.edges`` and ``msg.edge_feature_names``.

    Parameters
    ----------
    msg : scene_interfaces/SegmentArray
    pairs : (e, 2) int
        Segment ids (Segment.id) of source and target.
    values : (e, f) float
    names : sequence of str, length f
    """
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    values = np.asarray(values, dtype=np.float32).reshape(len(pairs), len(names))
    msg.edge_feature_names = list(names)
    msg.edges = [SegmentEdge(source=int(a), target=int(b), features=row)
                 for (a, b), row in zip(pairs, values)]
    return msg
