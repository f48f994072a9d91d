"""The node's parameter handling (no DDS: the config is built from a plain dict)."""
import pytest

node = pytest.importorskip('perception_node.node',
                           reason='rclpy / scene_interfaces not importable: source ros2_ws/env.sh')


def _values(**overrides):
    values = {name: spec.default for name, spec in node._all_parameters().items()}
    values.update(overrides)
    return values


@pytest.fixture
def perception():
    """A PerceptionNode in this process (rclpy initialised for it, shut down after)."""
    import rclpy
    rclpy.init()
    try:
        made = node.PerceptionNode()
        try:
            yield made
        finally:
            made.destroy_node()
    finally:
        rclpy.try_shutdown()


def test_defaults_build_a_config_with_the_pipeline_defaults():
    from perception_node.pipeline import PerceptionParams
    config = node._config_from(_values())
    assert config.method == 'region_growing'
    assert config.perception == PerceptionParams()
    assert config.sensor_position == (0.0, 0.0, 1.6)


def test_every_pipeline_parameter_is_declared_with_a_description():
    from perception_node.pipeline import PerceptionParams
    declared = node._all_parameters()
    for name in PerceptionParams().as_dict():
        assert node.RG_PREFIX + name in declared
        assert declared[node.RG_PREFIX + name].description


@pytest.mark.parametrize('overrides, match', [
    ({'method': 'magic'}, 'method'),
    ({'max_points': 0}, 'max_points'),
    ({'sensor_position': [0.0, 1.0]}, 'sensor_position'),
    ({'sensor_position': [0.0, float('nan'), 1.0]}, 'sensor_position: expected'),
    ({'sensor_position': [1e30, 0.0, 1.0]}, 'sensor_position: expected .* within 10000 m'),
    ({'marker_stride': 0}, 'marker_stride'),
    ({'region_growing.angle_threshold_deg': 95.0}, 'angle_threshold_deg'),
    ({'region_growing.feature_stride': 0}, 'feature_stride'),
    ({'cluster_eps': -1.0}, 'cluster_eps'),
    ({'seed': -1}, 'seed: expected an int >= 0'),
    ({'region_growing.adaptive_range_m': -1.0},
     r'adaptive_range_m: expected finite >= 0 metres \(0: off\)'),
])
def test_bad_parameters_are_refused_naming_them(overrides, match):
    with pytest.raises(ValueError, match=match):
        node._config_from(_values(**overrides))


FLOAT_PARAMETERS = sorted(name for name, spec in node._all_parameters().items()
                          if isinstance(spec.default, float))


def test_the_float_parameters_are_the_ones_checked_below():
    # a float parameter added later gets the inf/NaN test below without being listed
    assert 'region_growing.distance_threshold_m' in FLOAT_PARAMETERS
    assert 'cluster_eps' in FLOAT_PARAMETERS and len(FLOAT_PARAMETERS) == 13


@pytest.mark.parametrize('name', FLOAT_PARAMETERS)
@pytest.mark.parametrize('value', [float('inf'), float('-inf'), float('nan')])
def test_every_float_parameter_refuses_a_value_of_no_finite_size(name, value):
    # distance_threshold_m = inf was accepted: no continuity test, parallel surfaces joined
    short = name.removeprefix(node.RG_PREFIX)
    with pytest.raises(ValueError, match=f'^{short}: expected .*, got {value}$'):
        node._config_from(_values(**{name: value}))


def test_a_run_time_change_to_inf_is_refused_and_the_old_value_kept(perception):
    from rclpy.parameter import Parameter

    result = perception.set_parameters(
        [Parameter('region_growing.distance_threshold_m', value=float('inf'))])[0]
    assert not result.successful
    assert result.reason.startswith('distance_threshold_m: expected finite > 0 metres')
    assert perception.config.perception.distance_threshold_m == 0.03
    assert perception.get_parameter('region_growing.distance_threshold_m').value == 0.03


def test_region_growing_parameters_reach_the_pipeline():
    config = node._config_from(_values(**{'region_growing.stride': 2,
                                          'region_growing.edge_features': False}))
    assert config.perception.stride == 2 and config.perception.edge_features is False


def test_segment_handles_a_cloud_without_segments_and_an_unorganised_cloud(perception):
    import numpy as np
    from std_msgs.msg import Header

    from perception_node.pointcloud2 import arrays_to_cloud

    few = np.random.default_rng(0).normal(size=(50, 3)).astype(np.float32)
    out, points, labels = perception.segment(arrays_to_cloud(few, header=Header(
        frame_id='world')))
    assert len(out.segments) == 0 and len(out.edges) == 0
    assert out.method == 'smoothness_region_growing' and labels.shape == (50,)
    with pytest.raises(ValueError, match='no finite point'):
        perception.segment(arrays_to_cloud(np.full((4, 5, 3), np.nan, np.float32)))
    # 1e30 m was segmented into nothing, with an invalid cast in the voxel keys
    with pytest.raises(ValueError, match='beyond the 10000 m accepted'):
        perception.segment(arrays_to_cloud(few * np.float32(1e30)))


def test_a_camera_pose_of_no_finite_position_is_ignored(perception):
    # one NaN pose on camera/pose made every later cloud fail ('viewpoint: expected (3,)
    # finite'), segment_cloud requests included, until a good pose came
    import numpy as np
    from geometry_msgs.msg import PoseStamped
    from std_msgs.msg import Header

    from perception_node.pointcloud2 import arrays_to_cloud

    header = Header(frame_id='world')
    good = PoseStamped(header=header)
    good.pose.position.x, good.pose.position.z = 0.5, 1.5
    perception._on_pose(good)
    for value in (float('nan'), float('inf'), 1e30):
        bad = PoseStamped(header=header)
        bad.pose.position.x = value
        perception._on_pose(bad)
        np.testing.assert_array_equal(perception._viewpoint(header), [0.5, 0.0, 1.5])
    rng = np.random.default_rng(0)
    floor = np.c_[rng.uniform(0, 1, (3000, 2)), np.zeros(3000)].astype(np.float32)
    out, _, _ = perception.segment(arrays_to_cloud(floor, header=header))
    assert len(out.segments) == 1


def test_a_cloud_is_described_from_the_pose_of_its_own_stamp(perception):
    # the node took the last pose received: a cloud taken before the camera moved, and
    # segmented after the new pose had arrived, got the new viewpoint
    import numpy as np
    from geometry_msgs.msg import PoseStamped
    from rclpy.time import Time as RosTime
    from std_msgs.msg import Header

    for sec, x in ((10, 0.5), (11, 2.0)):
        pose = PoseStamped(header=Header(frame_id='world',
                                         stamp=RosTime(seconds=sec).to_msg()))
        pose.pose.position.x, pose.pose.position.z = x, 1.5
        perception._on_pose(pose)

    def at(sec, frame='world'):
        stamp = RosTime(seconds=sec).to_msg()
        return perception._viewpoint(Header(frame_id=frame, stamp=stamp)).tolist()
    assert at(10) == [0.5, 0.0, 1.5]
    assert at(11) == [2.0, 0.0, 1.5]
    assert at(0) == [2.0, 0.0, 1.5]          # no stamp: the latest
    assert at(10, 'map') == [0.0, 0.0, 1.6]  # no pose of that frame: sensor_position


def test_a_stamp_before_1970_is_an_ordinary_stamp(perception):
    # rclpy.time.Time.from_msg refused sec < 0 (an int32): segment_cloud answered a bare
    # 'Seconds value must not be negative' and such a pose was logged as an unexpected error
    from geometry_msgs.msg import PoseStamped
    from std_msgs.msg import Header

    def header(sec, nanosec=0):
        out = Header(frame_id='world')
        out.stamp.sec, out.stamp.nanosec = sec, nanosec
        return out

    pose = PoseStamped(header=header(-5))
    pose.pose.position.x, pose.pose.position.z = 0.5, 1.5
    perception._on_pose(pose)
    assert perception._viewpoint(header(-5)).tolist() == [0.5, 0.0, 1.5]
    assert node._stamp_ns(header(-1, 500_000_000).stamp) == -500_000_000


def test_at_a_stop_the_cloud_in_flight_does_not_wait_for_its_pose(perception):
    # no pose message is taken once the node stops: the last cloud waited 0.2 s for its own
    # pose and was warned 'no pose within 20 ms' (seen in 1 of 3 demo runs, at the stop)
    import time

    from geometry_msgs.msg import PoseStamped
    from rclpy.time import Time as RosTime
    from std_msgs.msg import Header

    pose = PoseStamped(header=Header(frame_id='world', stamp=RosTime(seconds=10).to_msg()))
    pose.pose.position.x = 0.5
    perception._on_pose(pose)
    warnings = []
    perception.get_logger().warning = lambda *a, **k: warnings.append(a)
    later = Header(frame_id='world', stamp=RosTime(seconds=11).to_msg())
    perception.on_stop_requested()
    started = time.monotonic()
    assert perception._viewpoint(later).tolist() == [0.5, 0.0, 0.0]
    assert time.monotonic() - started < 0.1 and warnings == []
