"""sensor_msgs/PointCloud2 <-> numpy, without per-point Python loops.

The conversion layer of the graph: every node turns a cloud into arrays
here, at the edge, and the algorithm code only sees arrays. A structured
dtype laid over ``msg.data`` reads any point layout (offsets, padding,
row padding) as a view; ``rgb`` is the PCL convention, a uint32
``0x00RRGGBB`` stored in a float32 field.
"""
from __future__ import annotations

from typing import NamedTuple, Optional

import numpy as np
from sensor_msgs.msg import PointField, PointCloud2
from std_msgs.msg import Header

_DATATYPES = {
    PointField.INT8: np.dtype('i1'), PointField.UINT8: np.dtype('u1'),
    PointField.INT16: np.dtype('<i2'), PointField.UINT16: np.dtype('<u2'),
    PointField.INT32: np.dtype('<i4'), PointField.UINT32: np.dtype('<u4'),
    PointField.FLOAT32: np.dtype('<f4'), PointField.FLOAT64: np.dtype('<f8'),
}


class PointCloudFormatError(ValueError):
    """A PointCloud2 message does not describe a readable x, y, z cloud."""


class CloudArrays(NamedTuple):
    """The arrays of one cloud.

    Attributes
    ----------
    points : (height, width, 3) float32 (or the dtype asked for), metres
        Coordinates; NaN where the sensor has no return. For an unorganised
        cloud height is 1.
    rgb : (height, width, 3) uint8 or None
        Colour, if the cloud has an ``rgb`` (or ``rgba``) field.
    """

    points: np.ndarray
    rgb: Optional[np.ndarray]

    @property
    def organised(self) -> bool:
        """True when the cloud is an image (height > 1)."""
        return self.points.shape[0] > 1


#: Datatypes read: coordinates are floats; a PCL colour is one 4-byte word.
_COORDINATE_TYPES = (PointField.FLOAT32, PointField.FLOAT64)
_COLOUR_TYPES = (PointField.FLOAT32, PointField.UINT32, PointField.INT32)


def _structured_dtype(msg: PointCloud2, names) -> np.dtype:
    fields = {f.name: f for f in msg.fields}
    formats, offsets, spans = [], [], []
    for name in names:
        field = fields[name]
        if field.datatype not in _DATATYPES:
            raise PointCloudFormatError(f'field {name!r}: unknown datatype {field.datatype}')
        allowed = _COORDINATE_TYPES if name in 'xyz' else _COLOUR_TYPES
        if field.datatype not in allowed:
            raise PointCloudFormatError(
                f'field {name!r}: datatype {field.datatype} ({_DATATYPES[field.datatype]}) is '
                f'not read; expected one of {[str(_DATATYPES[t]) for t in allowed]}'
                + (' metres' if name in 'xyz' else ' (packed 0x00RRGGBB)'))
        if field.count != 1:
            raise PointCloudFormatError(f'field {name!r}: count {field.count}, expected 1')
        dtype = _DATATYPES[field.datatype]
        if field.offset + dtype.itemsize > msg.point_step:
            raise PointCloudFormatError(
                f'field {name!r} at offset {field.offset} ({dtype.itemsize} bytes) does not fit '
                f'in point_step {msg.point_step}')
        formats.append(dtype)
        offsets.append(field.offset)
        spans.append((field.offset, field.offset + dtype.itemsize, name))
    spans.sort()
    for (_, end, a), (start, _, b) in zip(spans, spans[1:]):
        if start < end:
            raise PointCloudFormatError(f'fields {a!r} and {b!r} overlap')
    return np.dtype({'names': list(names), 'formats': formats, 'offsets': offsets,
                     'itemsize': msg.point_step})


def cloud_to_arrays(msg: PointCloud2, max_points: Optional[int] = None,
                    dtype=np.float32) -> CloudArrays:
    """Read the x, y, z (and rgb) of a PointCloud2 into arrays.

    Parameters
    ----------
    msg : sensor_msgs.msg.PointCloud2
        Little-endian cloud with float ``x``, ``y``, ``z`` fields (metres).
    max_points : int, optional
        Refuse clouds with more points than this (bounded memory).
    dtype : numpy dtype, optional
        Of the returned points: float32 (the default, as the sensor's), or float64 to
        keep float64 fields exact.

    Returns
    -------
    CloudArrays
        ``points`` as ``dtype`` (a copy, so the message may be released).

    Raises
    ------
    PointCloudFormatError
        Missing or repeated fields; x, y, z that are not float32/float64 or
        an rgb that is not a 4-byte word; a count other than 1; fields that
        overlap or lie outside ``point_step``; a wrong row step, a buffer of
        the wrong size, big-endian data or too many points.
    """
    all_names = [f.name for f in msg.fields]
    names = set(all_names)
    if len(names) != len(all_names):
        repeated = sorted({n for n in all_names if all_names.count(n) > 1})
        raise PointCloudFormatError(f'fields {repeated} appear more than once')
    missing = [n for n in ('x', 'y', 'z') if n not in names]
    if missing:
        raise PointCloudFormatError(f'cloud has no field(s) {missing}; fields are {sorted(names)}')
    if msg.is_bigendian:
        raise PointCloudFormatError('big-endian clouds are not supported')
    height, width = int(msg.height), int(msg.width)
    n = height * width
    if max_points is not None and n > max_points:
        raise PointCloudFormatError(f'cloud has {n} points, more than max_points={max_points}')
    if n == 0:
        raise PointCloudFormatError('cloud is empty (width * height == 0)')
    if msg.point_step <= 0:
        raise PointCloudFormatError(f'point_step must be positive, got {msg.point_step}')
    if msg.row_step < width * msg.point_step:
        raise PointCloudFormatError(
            f'row_step {msg.row_step} is less than width * point_step = {width * msg.point_step}')
    if len(msg.data) != height * msg.row_step:
        raise PointCloudFormatError(
            f'data has {len(msg.data)} bytes, expected height * row_step = {height * msg.row_step}')
    color_name = 'rgb' if 'rgb' in names else ('rgba' if 'rgba' in names else None)
    wanted = ['x', 'y', 'z'] + ([color_name] if color_name else [])
    layout = _structured_dtype(msg, wanted)
    buffer = np.frombuffer(msg.data, dtype=np.uint8).reshape(height, msg.row_step)
    rows = buffer[:, :width * msg.point_step]
    view = np.ndarray(shape=(height, width), dtype=layout, buffer=np.ascontiguousarray(rows).data)
    points = np.stack([view['x'], view['y'], view['z']], axis=-1).astype(dtype)
    rgb = None
    if color_name:
        packed = np.ascontiguousarray(view[color_name]).view(np.uint32) \
            if view[color_name].dtype.itemsize == 4 else view[color_name].astype(np.uint32)
        rgb = np.stack([(packed >> 16) & 0xFF, (packed >> 8) & 0xFF, packed & 0xFF],
                       axis=-1).astype(np.uint8)
    return CloudArrays(points, rgb)


def pack_rgb(rgb: np.ndarray) -> np.ndarray:
    """Pack (..., 3) uint8 colours into PCL's float32-stored uint32 0x00RRGGBB."""
    rgb = np.asarray(rgb, dtype=np.uint32)
    packed = (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]
    return packed.astype(np.uint32).view(np.float32)


def arrays_to_cloud(points: np.ndarray, rgb: Optional[np.ndarray] = None,
                    header: Optional[Header] = None) -> PointCloud2:
    """Build a PointCloud2 (x, y, z float32 [, rgb]) from arrays.

    Parameters
    ----------
    points : (n, 3) or (height, width, 3) float, metres
        An organised cloud keeps its shape; NaN marks no return and makes
        the cloud not dense.
    rgb : same leading shape as points, plus 3, uint8, optional
    header : std_msgs.msg.Header, optional

    Returns
    -------
    sensor_msgs.msg.PointCloud2
    """
    points = np.asarray(points)
    if points.ndim == 2 and points.shape[1] == 3:
        height, width = 1, points.shape[0]
    elif points.ndim == 3 and points.shape[2] == 3:
        height, width = points.shape[:2]
    else:
        raise ValueError(f'points: expected (n, 3) or (h, w, 3) float metres, got {points.shape}')
    if rgb is not None and np.shape(rgb) != points.shape:
        raise ValueError(f'rgb: expected shape {points.shape} uint8, got {np.shape(rgb)}')
    fields = [PointField(name=n, offset=4 * i, datatype=PointField.FLOAT32, count=1)
              for i, n in enumerate('xyz')]
    names, formats = ['x', 'y', 'z'], ['<f4'] * 3
    if rgb is not None:
        fields.append(PointField(name='rgb', offset=12, datatype=PointField.FLOAT32, count=1))
        names.append('rgb')
        formats.append('<f4')
    record = np.empty((height, width), dtype=np.dtype({'names': names, 'formats': formats}))
    flat = points.reshape(height, width, 3)
    record['x'], record['y'], record['z'] = flat[..., 0], flat[..., 1], flat[..., 2]
    if rgb is not None:
        record['rgb'] = pack_rgb(np.asarray(rgb).reshape(height, width, 3))
    msg = PointCloud2()
    if header is not None:
        msg.header = header
    msg.height, msg.width = height, width
    msg.fields = fields
    msg.is_bigendian = False
    msg.point_step = record.dtype.itemsize
    msg.row_step = msg.point_step * width
    msg.is_dense = bool(np.isfinite(flat).all())
    msg.data = record.tobytes()
    return msg
