"""PointCloud2 <-> numpy round trips and the errors on malformed clouds."""
import numpy as np
import pytest
from sensor_msgs.msg import PointCloud2, PointField

from perception_node.pointcloud2 import (PointCloudFormatError, arrays_to_cloud, cloud_to_arrays,
                                         pack_rgb)


def _organised(h=4, w=5, seed=0):
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(h, w, 3)).astype(np.float32)
    points[0, 1] = np.nan
    points[2, :] = np.nan
    rgb = rng.integers(0, 256, size=(h, w, 3), dtype=np.uint8)
    return points, rgb


def test_organised_round_trip_keeps_shape_nans_and_colour():
    points, rgb = _organised()
    msg = arrays_to_cloud(points, rgb)
    assert (msg.height, msg.width, msg.point_step, msg.row_step) == (4, 5, 16, 80)
    assert not msg.is_dense
    back = cloud_to_arrays(msg)
    assert back.organised
    np.testing.assert_array_equal(np.isnan(back.points), np.isnan(points))
    np.testing.assert_array_equal(back.points[np.isfinite(points)], points[np.isfinite(points)])
    np.testing.assert_array_equal(back.rgb, rgb)


def test_unorganised_round_trip_without_colour():
    points = np.arange(30, dtype=np.float32).reshape(10, 3)
    msg = arrays_to_cloud(points)
    assert (msg.height, msg.width, msg.point_step) == (1, 10, 12) and msg.is_dense
    back = cloud_to_arrays(msg)
    assert back.rgb is None and not back.organised
    np.testing.assert_array_equal(back.points.reshape(-1, 3), points)


def test_rgb_packing_is_pcl_0x00rrggbb():
    packed = pack_rgb(np.array([[0x12, 0x34, 0x56]], dtype=np.uint8))
    assert packed.dtype == np.float32
    assert packed.view(np.uint32)[0] == 0x123456


def test_padded_points_and_rows_are_read():
    # x, y, z at 0, 4, 8; 4 bytes of padding, rgb at 16; point_step 24; 8 bytes row padding.
    h, w, step = 2, 3, 24
    row_step = w * step + 8
    buf = np.zeros(h * row_step, dtype=np.uint8)
    expected = np.arange(h * w * 3, dtype=np.float32).reshape(h, w, 3)
    for r in range(h):
        for c in range(w):
            base = r * row_step + c * step
            buf[base:base + 12] = np.frombuffer(expected[r, c].tobytes(), dtype=np.uint8)
            buf[base + 16:base + 20] = np.frombuffer(np.uint32(0xFF0000).tobytes(), dtype=np.uint8)
    msg = PointCloud2(height=h, width=w, point_step=step, row_step=row_step, is_dense=True)
    msg.fields = [PointField(name=n, offset=4 * i, datatype=PointField.FLOAT32, count=1)
                  for i, n in enumerate('xyz')]
    msg.fields.append(PointField(name='rgb', offset=16, datatype=PointField.FLOAT32, count=1))
    msg.data = buf.tobytes()
    back = cloud_to_arrays(msg)
    np.testing.assert_array_equal(back.points, expected)
    assert (back.rgb[..., 0] == 255).all() and (back.rgb[..., 1:] == 0).all()


def _xyz_msg(n=4, point_step=12):
    msg = PointCloud2(height=1, width=n, point_step=point_step, row_step=n * point_step)
    msg.fields = [PointField(name=c, offset=4 * i, datatype=PointField.FLOAT32, count=1)
                  for i, c in enumerate('xyz')]
    msg.data = bytes(n * point_step)
    return msg


def test_empty_cloud_is_an_error():
    msg = _xyz_msg()
    msg.width, msg.row_step, msg.data = 0, 0, b''
    with pytest.raises(PointCloudFormatError, match='empty'):
        cloud_to_arrays(msg)


def test_missing_fields_are_named():
    msg = _xyz_msg()
    msg.fields = msg.fields[:2]
    with pytest.raises(PointCloudFormatError, match=r"no field\(s\) \['z'\]"):
        cloud_to_arrays(msg)


def test_wrong_point_step_is_an_error():
    msg = _xyz_msg()
    msg.point_step = 8          # z at offset 8 no longer fits
    msg.row_step = 4 * 8
    msg.data = bytes(32)
    with pytest.raises(PointCloudFormatError, match='does not fit in point_step'):
        cloud_to_arrays(msg)


def test_wrong_buffer_size_is_an_error():
    msg = _xyz_msg()
    msg.data = bytes(47)
    with pytest.raises(PointCloudFormatError, match='expected height \\* row_step'):
        cloud_to_arrays(msg)


def test_too_many_points_are_refused_before_reading():
    msg = _xyz_msg(n=100)
    with pytest.raises(PointCloudFormatError, match='max_points'):
        cloud_to_arrays(msg, max_points=99)


def test_big_endian_is_refused():
    msg = _xyz_msg()
    msg.is_bigendian = True
    with pytest.raises(PointCloudFormatError, match='big-endian'):
        cloud_to_arrays(msg)


def test_arrays_to_cloud_checks_shapes():
    with pytest.raises(ValueError, match=r'expected \(n, 3\)'):
        arrays_to_cloud(np.zeros((5, 4)))
    with pytest.raises(ValueError, match='rgb'):
        arrays_to_cloud(np.zeros((5, 3)), np.zeros((4, 3), dtype=np.uint8))


def test_a_real_ten_million_point_cloud_is_refused_without_copying_it():
    # 10 M points x 12 bytes = 120 MB of real data, as a node would receive it.
    msg = _xyz_msg(n=1)
    msg.width, msg.row_step = 10_000_000, 120_000_000
    msg.data = bytes(120_000_000)
    with pytest.raises(PointCloudFormatError, match='10000000 points, more than max_points=2000000'):
        cloud_to_arrays(msg, max_points=2_000_000)


def _field(name, offset, datatype=PointField.FLOAT32, count=1):
    return PointField(name=name, offset=offset, datatype=datatype, count=count)


@pytest.mark.parametrize('fields, step, message', [
    # each was read without a word: y over x, int8 "metres", a colour byte as 0x00RRGGBB,
    # a field repeated (the last one won), a field of 0 or 3 elements read as one
    ([_field('x', 0), _field('y', 0), _field('z', 4)], 12, "fields 'x' and 'y' overlap"),
    ([_field('x', 0, PointField.INT8), _field('y', 1, PointField.INT8),
      _field('z', 2, PointField.INT8)], 3, r"field 'x': datatype 1 \(int8\) is not read"),
    ([_field('x', 0), _field('y', 4), _field('z', 8), _field('rgb', 12, PointField.UINT8)], 13,
     r"field 'rgb': datatype 2 \(uint8\) is not read"),
    ([_field('x', 0), _field('y', 4), _field('z', 8), _field('x', 0)], 12,
     r"fields \['x'\] appear more than once"),
    ([_field('x', 0, count=0), _field('y', 4), _field('z', 8)], 12, "count 0, expected 1"),
    ([_field('x', 0, count=3), _field('y', 4), _field('z', 8)], 12, "count 3, expected 1"),
])
def test_fields_that_cannot_be_read_as_they_say_are_refused(fields, step, message):
    msg = PointCloud2(height=1, width=4, point_step=step, row_step=4 * step, fields=fields)
    msg.data = bytes(4 * step)
    with pytest.raises(PointCloudFormatError, match=message):
        cloud_to_arrays(msg)


def test_float64_coordinates_and_uint32_colour_are_read():
    step = 28
    record = np.zeros(3, dtype=np.dtype({'names': ['x', 'y', 'z', 'rgb'],
                                         'formats': ['<f8', '<f8', '<f8', '<u4'],
                                         'offsets': [0, 8, 16, 24], 'itemsize': step}))
    record['x'], record['y'], record['z'], record['rgb'] = [1.0, 2.0, 3.0], 0.5, -1.0, 0x00FF00
    msg = PointCloud2(height=1, width=3, point_step=step, row_step=3 * step,
                      fields=[_field('x', 0, PointField.FLOAT64), _field('y', 8, PointField.FLOAT64),
                              _field('z', 16, PointField.FLOAT64),
                              _field('rgb', 24, PointField.UINT32)])
    msg.data = record.tobytes()
    back = cloud_to_arrays(msg)
    np.testing.assert_array_equal(back.points[0, :, 0], [1.0, 2.0, 3.0])
    assert (back.rgb[..., 1] == 255).all() and (back.rgb[..., [0, 2]] == 0).all()
    # float32 by default; dtype=float64 keeps float64 fields exact
    record['x'] = [1.0 + 1e-12, 2.0, 3.0]
    msg.data = record.tobytes()
    assert cloud_to_arrays(msg).points.dtype == np.float32
    exact = cloud_to_arrays(msg, dtype=np.float64).points
    assert exact.dtype == np.float64 and exact[0, 0, 0] == 1.0 + 1e-12
