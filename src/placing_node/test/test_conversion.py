"""cloud_points answers every malformed PointCloud2 with a PlacingInputError naming the cloud."""
import numpy as np
import pytest

pytest.importorskip('sensor_msgs', reason='ROS 2 is not importable: source ros2_ws/env.sh')

from sensor_msgs.msg import PointField  # noqa: E402

from placing_node.clouds import PlacingInputError  # noqa: E402
from placing_node.conversion import cloud_points, points_to_cloud  # noqa: E402

F32, F64 = PointField.FLOAT32, PointField.FLOAT64


def _cloud(**fields):
    msg = points_to_cloud(np.random.default_rng(0).uniform(0, 1, (10, 3)))
    for name, value in fields.items():
        setattr(msg, name, value)
    return msg


def _fields(*spec):
    return [PointField(name=n, offset=o, datatype=t, count=1) for n, o, t in spec]


@pytest.mark.parametrize('changes, match', [
    # perception_node's reader answers each; cloud_points puts the cloud's name first
    ({'point_step': 4, 'row_step': 40, 'data': b'\x00' * 40},
     "field 'y' at offset 4 \\(4 bytes\\) does not fit in point_step 4"),
    ({'point_step': 4, 'row_step': 40}, 'data has 120 bytes, expected height \\* row_step = 40'),
    ({'point_step': 0}, 'point_step must be positive, got 0'),
    ({'fields': _fields(('x', 0, F32), ('y', 4, F32), ('z', 20, F32))},
     "field 'z' at offset 20 .* does not fit in point_step 12"),
    ({'fields': _fields(('x', 0, F64), ('y', 4, F32), ('z', 8, F32))}, "fields 'x' and 'y' overlap"),
    ({'fields': _fields(('x', 0, F32), ('y', 0, F32), ('z', 8, F32))}, "fields 'x' and 'y' overlap"),
    ({'fields': _fields(('x', 0, PointField.INT32), ('y', 4, F32), ('z', 8, F32))},
     "field 'x': datatype 5 \\(int32\\) is not read; expected one of \\['float32', 'float64'\\]"),
    ({'fields': _fields(('x', 0, F32), ('y', 4, F32))},
     "cloud has no field\\(s\\) \\['z'\\]; fields are \\['x', 'y'\\]"),
    ({'is_bigendian': True}, 'big-endian'),
    ({'row_step': 0}, 'row_step 0 is less than width \\* point_step = 120'),
    ({'data': b'\x00' * 5}, 'data has 5 bytes'),
    ({'width': 10 ** 9}, '1000000000 points, more than the 500000 read from one cloud'),
    ({'fields': _fields(('x', 0, F32), ('x', 4, F32), ('y', 4, F32), ('z', 8, F32))},
     "fields \\['x'\\] appear more than once"),
    ({'fields': [PointField(name='x', offset=0, datatype=F32, count=3)]
      + _fields(('y', 4, F32), ('z', 8, F32))},
     "field 'x': count 3, expected 1"),
])
def test_malformed_clouds_are_refused_by_name(changes, match):
    with pytest.raises(PlacingInputError, match=f'^area cloud: {match}'):
        cloud_points(_cloud(**changes), name='area cloud')


def test_padded_and_float64_clouds_are_read():
    pts = np.random.default_rng(1).uniform(-1, 1, (7, 3))
    msg = points_to_cloud(pts)
    msg.fields = _fields(('x', 0, F64), ('y', 8, F64), ('z', 16, F64))
    msg.point_step, msg.row_step = 32, 32 * 7      # 8 bytes of padding per point
    msg.data = np.hstack([pts, np.zeros((7, 1))]).tobytes()
    np.testing.assert_array_equal(cloud_points(msg), pts)


def test_far_coordinates_are_refused_by_name():
    """10^7 m away float32 has a metre's resolution: was refused as a 'degenerate cloud'."""
    far = points_to_cloud(np.random.default_rng(2).uniform(0, 1, (50, 3)) + 1e7)
    with pytest.raises(PlacingInputError, match='^area cloud: a coordinate of 1e\\+07 m, beyond'):
        cloud_points(far, name='area cloud')
