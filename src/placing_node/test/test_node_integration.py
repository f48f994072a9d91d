"""placing_node as a separate process, over DDS: ranking, the stability check, and bad input answered."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

pytestmark = pytest.mark.integration

rclpy = pytest.importorskip('rclpy', reason='ROS 2 is not importable: source ros2_ws/env.sh')
try:
    from scene_interfaces.msg import PlacingItem
    from scene_interfaces.srv import PlanPlacements
except ImportError:   # pragma: no cover - depends on the environment
    pytest.skip('scene_interfaces is not built: run bash ros2_ws/setup.sh and source ros2_ws/env.sh',
                allow_module_level=True)

from placing_node.conversion import cloud_points, points_to_cloud, pose_arrays, pose_msg  # noqa: E402
from placing_node.ranking import PlacementModel  # noqa: E402


def _wait(predicate, timeout, interval=0.1):
    deadline = time.monotonic() + timeout
    while not predicate() and time.monotonic() < deadline:
        time.sleep(interval)
    return predicate()


MAX_CHECKS = 10


def _plane():
    g = np.arange(-0.2, 0.2001, 0.01)
    xx, yy = np.meshgrid(g, g)
    return np.column_stack([xx.ravel(), yy.ravel(), 0.7 + 0.001 * np.sin(9 * xx.ravel())])


def _box(scale=1.0):
    rng = np.random.default_rng(2)
    pts = rng.uniform(-1, 1, (400, 3))
    pts[np.arange(400), rng.integers(0, 3, 400)] = rng.choice([-1.0, 1.0], 400)
    return pts * (0.04, 0.03, 0.02) * scale + (1.0, 2.0, 0.9)


def test_cloud_and_pose_round_trip():
    pts = _box()
    np.testing.assert_allclose(cloud_points(points_to_cloud(pts)), pts.astype(np.float32), rtol=0, atol=0)
    with_nan = np.concatenate([pts, [[np.nan, 0, 0]]])
    assert len(cloud_points(points_to_cloud(with_nan))) == len(pts)
    from scipy.spatial.transform import Rotation
    rot = Rotation.from_euler('xyz', (0.3, -0.2, 1.0)).as_matrix()
    r2, t2 = pose_arrays(pose_msg(rot, (1.0, 2.0, 3.0)))
    np.testing.assert_allclose(r2, rot, atol=1e-12)
    np.testing.assert_allclose(t2, (1.0, 2.0, 3.0))


@pytest.fixture(scope='module')
def node_process(tmp_path_factory):
    tmp = tmp_path_factory.mktemp('placing')
    coef = np.zeros((2, 145))
    coef[0, 0] = -100.0  # box|table: prefer a short fall
    coef[1, 0] = 100.0   # cup|table: prefer a long one
    model = tmp / 'model.npz'
    PlacementModel(coef, [0.0, 0.0], ['box|table', 'cup|table']).save(model)
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_DOMAIN_ID=os.environ.get('ROS_DOMAIN_ID', '44'))
    os.environ.update(ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID=env['ROS_DOMAIN_ID'])
    log = open(tmp / 'placing_node.log', 'wb')
    proc = subprocess.Popen([sys.executable, '-m', 'placing_node.node', '--ros-args',
                             '-p', f'model_path:={model}', '-p', 'n_candidates:=50',
                             '-p', f'max_stability_checks:={MAX_CHECKS}'],
                            env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    yield proc
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    log.close()


@pytest.fixture(scope='module')
def client_node(node_process):
    from rclpy.executors import SingleThreadedExecutor
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('placing_test_probe', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    client = node.create_client(PlanPlacements, '/plan_placements')
    assert client.wait_for_service(timeout_sec=60.0), 'plan_placements did not appear'
    yield client
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=context)
    thread.join(timeout=5)


def _slope(degrees=60.0):
    """A 40 x 40 cm plane tilted about x by ``degrees``: nothing stays on it (friction 0.6)."""
    g = np.arange(-0.2, 0.2001, 0.01)
    xx, yy = np.meshgrid(g, g)
    t = np.deg2rad(degrees)
    return np.column_stack([xx.ravel(), yy.ravel() * np.cos(t), 0.7 + yy.ravel() * np.sin(t)])


def _request(objects, areas, top_k=3, check_stability=False, object_class='box'):
    req = PlanPlacements.Request()
    req.check_stability = check_stability
    req.objects = [PlacingItem(id=f'o{i}', item_class=object_class, cloud=points_to_cloud(p))
                   for i, p in enumerate(objects)]
    req.areas = [PlacingItem(id=f'a{i}', item_class='table', cloud=points_to_cloud(p)) for i, p in enumerate(areas)]
    req.top_k = top_k
    return req


def _call(client, request, timeout=60.0):
    future = client.call_async(request)
    assert _wait(future.done, timeout), 'plan_placements did not answer'
    return future.result()


def _assert_good_answer(client, top_k=3):
    """A good request is answered in full: ``top_k`` placements, best first, on the table top."""
    ok = _call(client, _request([_box()], [_plane()], top_k=top_k))
    assert ok.success, ok.message
    assert len(ok.placements) == top_k
    scores = [p.score for p in ok.placements]
    assert scores == sorted(scores, reverse=True)
    assert ok.placements[0].object_id == 'o0' and ok.placements[0].target_id == 'a0'
    assert abs(ok.placements[0].pose.position.z - 0.7) < 0.1  # on the table top


def _assert_refused_then_good(client, node_process, request, words):
    bad = _call(client, request)
    assert not bad.success and not bad.placements and words in bad.message, bad.message
    assert node_process.poll() is None
    _assert_good_answer(client)  # nothing lost


def test_ranks_placements_and_answers_bad_input(client_node, node_process):
    _assert_good_answer(client_node)
    collinear = np.outer(np.linspace(0, 0.1, 30), (1.0, 1.0, 0.0))
    for check in (False, True):
        for objects, areas, words in (([np.zeros((0, 3))], [_plane()], 'object cloud is empty'),
                                      ([_box()], [np.full((20, 3), np.nan)], 'area cloud is empty'),
                                      ([np.ones((1, 3))], [_plane()], 'at least 4 points, got 1'),
                                      ([_box()[:3]], [_plane()], 'at least 4 points, got 3'),
                                      ([collinear], [_plane()], 'degenerate'),
                                      ([_box()], [collinear + (0, 0, 0.7)], 'area_points: degenerate'),
                                      ([_box(scale=15.0)], [_plane()], 'larger than its area'),
                                      ([_box(), _box()], [_plane()], 'exactly one object')):
            _assert_refused_then_good(client_node, node_process,
                                      _request(objects, areas, check_stability=check), words)
    default = _call(client_node, _request([_box()], [_plane()], top_k=0))
    assert default.success and len(default.placements) == 5  # top_k 0: the node's default


def test_malformed_oversized_and_misframed_clouds_are_refused(client_node, node_process):
    from sensor_msgs.msg import PointField
    short_step = _request([_box()], [_plane()])
    short_step.objects[0].cloud.point_step = 4        # fields x, y, z need 12 bytes
    short_step.objects[0].cloud.row_step = 4 * short_step.objects[0].cloud.width
    no_z = _request([_box()], [_plane()])
    no_z.areas[0].cloud.fields = no_z.areas[0].cloud.fields[:2]
    ints = _request([_box()], [_plane()])
    ints.objects[0].cloud.fields[2].datatype = PointField.INT32
    short_data = _request([_box()], [_plane()])
    short_data.objects[0].cloud.data = short_data.objects[0].cloud.data[:100]
    rng = np.random.default_rng(3)
    huge_area = rng.uniform(0, 1, (500_001, 3)) * (0.4, 0.4, 0.01) + (-0.2, -0.2, 0.7)
    dense_object = rng.uniform(-1, 1, (20_001, 3)) * (0.04, 0.03, 0.02)
    misframed = _request([_box()], [_plane()])
    misframed.header.frame_id = 'map'
    misframed.objects[0].cloud.header.frame_id = 'camera'
    for request, words in (
            (short_step, 'object cloud: data has 4800 bytes, expected height * row_step = 1600'),
            (no_z, "area cloud: cloud has no field(s) ['z']; fields are ['x', 'y']"),
            (ints, "object cloud: field 'z': datatype 5 (int32) is not read"),
            (short_data, 'object cloud: data has 100 bytes, expected height * row_step = 4800'),
            (_request([_box()], [huge_area]), 'area cloud: 500001 points, more than the 500000 read from one cloud'),
            (_request([dense_object], [_plane()]), '20001 points, more than the 20000 accepted'),
            (misframed, "frames differ (request header 'map', object cloud 'camera', area cloud ''")):
        _assert_refused_then_good(client_node, node_process, request, words)
    same_frame = _request([_box()], [_plane()])
    same_frame.header.frame_id = same_frame.areas[0].cloud.header.frame_id = 'table'
    assert _call(client_node, same_frame).success


def test_coplanar_clouds_and_absurd_top_k_are_answered(client_node, node_process):
    flat_area = _plane()
    flat_area[:, 2] = 0.7                              # an exactly flat table top
    sheet = np.column_stack([np.random.default_rng(4).uniform(-0.05, 0.05, (200, 2)), np.zeros(200)])
    for objects, areas in (([_box()], [flat_area]), ([sheet], [_plane()])):
        for check in (False, True):
            ok = _call(client_node, _request(objects, areas, check_stability=check))
            assert ok.success and ok.placements, ok.message
            assert all(0.69 < p.pose.position.z < 0.8 for p in ok.placements), ok.message
    every = _call(client_node, _request([_box()], [_plane()], top_k=2 ** 32 - 1))
    assert every.success and 0 < len(every.placements) <= 50, every.message  # n_candidates: 50
    assert f'only {len(every.placements)} of the {2 ** 32 - 1} requested' in every.message, every.message
    checked = _call(client_node, _request([_box()], [_plane()], top_k=2 ** 32 - 1, check_stability=True))
    assert checked.success and f'of the {2 ** 32 - 1} requested' in checked.message, checked.message
    assert f'{MAX_CHECKS} of the' in checked.message, checked.message  # the check stays bounded
    assert node_process.poll() is None
    _assert_good_answer(client_node)


def test_check_stability_keeps_placements_that_stay_or_says_none_did(client_node, node_process):
    ok = _call(client_node, _request([_box()], [_plane()], check_stability=True))
    assert ok.success, ok.message
    assert 1 <= len(ok.placements) <= 3 and 'stayed in the stability check' in ok.message, ok.message
    assert all(p.stability_score == 1.0 for p in ok.placements)
    scores = [p.score for p in ok.placements]
    assert scores == sorted(scores, reverse=True)  # still in rank order
    centred = _box() - _box().mean(axis=0)
    for p in ok.placements:  # resting on the table top: the lowest point a few mm above it
        rot, trans = pose_arrays(p.pose)
        assert 0.7 < (centred @ rot.T + trans)[:, 2].min() < 0.715
    none = _call(client_node, _request([_box()], [_slope()], check_stability=True))
    assert not none.success and not none.placements
    assert 'no placement stayed' in none.message and f'{MAX_CHECKS} of the' in none.message, none.message
    assert node_process.poll() is None
    assert _call(client_node, _request([_box()], [_plane()])).success  # and it keeps answering


def test_a_known_pair_is_ranked_by_its_task_model_and_a_new_one_by_the_vote(client_node, node_process):
    own = _call(client_node, _request([_box()], [_plane()]))
    assert own.success and 'ranked by the task model box|table' in own.message, own.message
    new = _call(client_node, _request([_box()], [_plane()], object_class='bowl'))
    assert new.success and 'vote of 2 task models (bowl|table is not one of them)' in new.message, new.message
    checked = _call(client_node, _request([_box()], [_plane()], check_stability=True, object_class='cup'))
    assert checked.success and 'ranked by the task model cup|table' in checked.message, checked.message


def test_the_parameter_file_gives_the_node_defaults():
    from pathlib import Path

    import yaml
    from placing_node.node import _PARAMETERS
    config = Path(__file__).resolve().parents[1] / 'config' / 'placing_node.yaml'
    values = yaml.safe_load(config.read_text())['/**']['ros__parameters']
    assert values == {name: spec.default for name, spec in _PARAMETERS.items()}
