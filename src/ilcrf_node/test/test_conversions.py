"""Message conversions (need the built scene_interfaces; skipped without them)."""

import math

import numpy as np
import pytest

pytest.importorskip('scene_interfaces.msg', reason='scene_interfaces is not built/sourced')
pytest.importorskip('visualization_msgs.msg', reason='ROS message packages are not sourced')

from ilcrf_node import conversions  # noqa: E402
from ilcrf_node.ilcrf import ILCRF  # noqa: E402
from scene_interfaces.srv import ArrangeObjects  # noqa: E402
from std_msgs.msg import Header  # noqa: E402
from toy_rooms import desk_room, desk_training_rooms  # noqa: E402


@pytest.fixture(scope='module')
def result():
    model = ILCRF(n_train_iter=5, n_test_iter=10, burn_in=3, random_state=0)
    model.fit(desk_training_rooms(n_rooms=2, n_arr=1))
    room = desk_room('t', desk_xy=(2.0, 0.6), desk_yaw=np.pi / 2)[0]
    return model, room, model.arrange(room, ['monitor', 'keyboard', 'keyboard'], random_state=0)


def test_yaw_quaternion_roundtrip():
    for yaw in (0.0, 1.0, -2.5, math.pi):
        q = conversions.yaw_to_quaternion(yaw)
        rot = conversions.quaternion_to_matrix(q)
        assert math.atan2(rot[1, 0], rot[0, 0]) == pytest.approx(math.atan2(math.sin(yaw),
                                                                            math.cos(yaw)))


def test_request_classes_expands_counts():
    req = ArrangeObjects.Request(object_classes=['book', 'mouse'], counts=[2, 1])
    assert conversions.request_classes(req) == ['book', 'book', 'mouse']
    assert conversions.request_classes(ArrangeObjects.Request(object_classes=['a'])) == ['a']
    with pytest.raises(ValueError, match='counts'):
        conversions.request_classes(ArrangeObjects.Request(object_classes=['a'], counts=[1, 2]))


def test_request_needs_exactly_one_scene():
    with pytest.raises(ValueError, match='exactly one'):
        conversions.request_to_scene(ArrangeObjects.Request())
    with pytest.raises(ValueError, match='malformed JSON'):
        conversions.request_to_scene(ArrangeObjects.Request(scene_json='{'))


def _segments_request(label='tableTop', orientation=(0.0, 0.0, 0.0, 1.0), ids=(1,),
                      size=(1.0, 0.6, 0.05)):
    from scene_interfaces.msg import LabeledScene, Segment, SegmentArray, SegmentLabel
    segments = []
    for k in ids:
        seg = Segment(id=k)
        seg.bbox_pose.position.x, seg.bbox_pose.position.y, seg.bbox_pose.position.z = 2.0, 2.0, 0.4
        o = seg.bbox_pose.orientation
        o.x, o.y, o.z, o.w = orientation
        seg.bbox_size.x, seg.bbox_size.y, seg.bbox_size.z = size
        segments.append(seg)
    return ArrangeObjects.Request(scene_segments=SegmentArray(segments=segments),
                                  scene_labels=LabeledScene(labels=[SegmentLabel(segment_id=1,
                                                                                 label=label)]),
                                  object_classes=['monitor'])


@pytest.mark.parametrize('request_, message', [
    # each was accepted: an unknown label as an obstacle, a zero or NaN quaternion as the
    # identity, a repeated id by its last segment
    (_segments_request(label='spaceship'), r"unknown label\(s\) \['spaceship'\]"),
    (_segments_request(orientation=(0.0, 0.0, 0.0, 0.0)), 'finite non-zero quaternion'),
    (_segments_request(orientation=(0.0, 0.0, 0.0, math.nan)), 'finite non-zero quaternion'),
    (_segments_request(ids=(1, 1)), 'segment ids repeat'),
    # a negative extent was made a 1 cm box ('no location for any human pose' in the end)
    (_segments_request(size=(-1.0, 0.6, 0.05)), r'segment 1 bbox_size: expected finite'),
    (_segments_request(size=(1.0, math.inf, 0.05)), r'segment 1 bbox_size: expected finite'),
    # RecursionError, and a 100 km room (189 TiB of candidate grid) raised out of the callback
    (ArrangeObjects.Request(scene_json='[' * 100_000), 'nested deeper'),
])
def test_bad_scenes_are_value_errors(request_, message):
    with pytest.raises(ValueError, match=message):
        conversions.request_to_scene(request_)


def test_a_room_kilometres_across_is_refused():
    import json
    from ilcrf_node.errors import ArrangementError
    from test_scene_adapter import _scene
    data = _scene()
    data['room']['outline'] = [[0, 0], [1e5, 0], [1e5, 1e5], [0, 1e5]]
    with pytest.raises(ArrangementError, match='more than the 20 m across'):
        conversions.request_to_scene(ArrangeObjects.Request(scene_json=json.dumps(data)))


def test_an_unknown_part_label_in_scene_json_is_refused():
    # it was taken as an obstacle without a word (as unknown segment labels once were)
    import json
    from test_scene_adapter import _scene
    data = _scene()
    data['furniture'][0]['parts'][0]['label'] = 'weird'
    with pytest.raises(ValueError, match=r"unknown furniture part label\(s\) \['weird'\]"):
        conversions.request_to_scene(ArrangeObjects.Request(scene_json=json.dumps(data)))


def test_a_scene_of_too_many_objects_is_refused():
    import json
    from ilcrf_node.errors import ArrangementError
    from test_scene_adapter import _scene
    data = _scene()
    data['objects'] = [dict(data['objects'][0], id=f'm{k}') for k in range(6000)]
    with pytest.raises(ArrangementError, match='6002 parts and objects, more than the 5000'):
        conversions.request_to_scene(ArrangeObjects.Request(scene_json=json.dumps(data)))


def test_absurd_counts_are_refused_before_expanding():
    # 4e9 instances were expanded into a list of 4e9 strings
    with pytest.raises(ValueError, match='4000000000 object instances'):
        conversions.request_classes(ArrangeObjects.Request(object_classes=['book'],
                                                           counts=[4_000_000_000]))


def test_response_messages(result):
    model, room, res = result
    placements = conversions.placements_to_msgs(res, room)
    assert [p.object_id for p in placements] == ['monitor_0', 'keyboard_0', 'keyboard_1']
    assert placements[0].pose.position.z == pytest.approx(res.positions[0, 2])
    heat = conversions.heatmaps_to_msgs(res, room, Header(frame_id='world'), resolution=0.2)
    assert [h.object_class for h in heat] == ['monitor', 'keyboard']
    assert all(abs(sum(h.probabilities) - 1.0) < 1e-4 for h in heat)
    assert heat[0].width == 20 and heat[0].height == 20
    humans = conversions.humans_to_msgs(res, model._library())
    assert humans and abs(sum(h.weight for h in humans) - 1.0) < 1e-5
    assert len(humans[0].joints) == 15
    markers = conversions.humans_to_markers(humans, Header(frame_id='world'))
    assert len(markers.markers) == 1 + 2 * len(humans)
    assert len(markers.markers[1].points) == 2 * 15  # 15 bones as a line list


def test_target_is_the_rotated_desk_top_under_the_placement():
    from types import SimpleNamespace

    # Desk top 0.7 m deep (along its front) x 1.2 m wide, its front turned to +y: a point
    # 0.5 m from its centre along world x lies on it, one 0.5 m along world y does not;
    # an axis-aligned test would say the opposite of both.
    room = desk_room('rot', desk_xy=(2.0, 2.0), desk_yaw=np.pi / 2)[0]
    placed = SimpleNamespace(classes=['book', 'book'],
                             positions=np.array([[2.5, 2.0, 0.74], [2.0, 2.5, 0.74]]),
                             yaws=np.zeros(2), scores=np.ones(2))
    on_desk, off_desk = conversions.placements_to_msgs(placed, room)
    assert on_desk.target_id.startswith('tableTop')
    assert off_desk.target_id == 'floor'
