"""Parameters and requests of placing_node found wrong in a user-acceptance review: each is
refused with the reason where it used to break every later request, and the same request
gives the same answer.

The node runs in this process as its ``main`` runs it and is called over DDS (loopback) by a
client of its own context (``tests/service_testing.py``).
"""
import sys
from pathlib import Path

import numpy as np
import pytest

rclpy = pytest.importorskip('rclpy', reason='ROS 2 is not importable: source ros2_ws/env.sh')
node_module = pytest.importorskip('placing_node.node',
                                  reason='scene_interfaces not importable: source ros2_ws/env.sh')

sys.path.append(str(Path(__file__).resolve().parents[3] / 'tests'))
from service_testing import serve  # noqa: E402


def _request():
    from scene_interfaces.msg import PlacingItem
    from scene_interfaces.srv import PlanPlacements

    from placing_node.conversion import points_to_cloud
    grid = np.arange(-0.2, 0.2001, 0.01)
    xx, yy = np.meshgrid(grid, grid)
    table = np.column_stack([xx.ravel(), yy.ravel(), np.full(xx.size, 0.7)])
    box = np.random.default_rng(2).uniform(-1, 1, (400, 3)) * (0.04, 0.03, 0.02)
    return PlanPlacements.Request(
        top_k=3, objects=[PlacingItem(id='o0', item_class='box', cloud=points_to_cloud(box))],
        areas=[PlacingItem(id='a0', item_class='table', cloud=points_to_cloud(table))])


def test_bad_parameters_are_refused_and_requests_still_answered(tmp_path):
    from scene_interfaces.srv import PlanPlacements

    from placing_node.ranking import PlacementModel
    np.savez(tmp_path / 'no_keys.npz', weights=np.zeros(3))
    (tmp_path / 'text.npz').write_text('not a model')
    PlacementModel(np.zeros((1, 10)), [0.0], ['box|table']).save(tmp_path / 'ten.npz')
    refused = (
        # outside the declared ranges: refused by rclpy, before the node's own check
        ('seed', -1, 'Parameter seed out of range. Min: 0'),  # accepted; then every request failed
        ('n_candidates', 10 ** 9, 'Parameter n_candidates out of range. Min: 1, Max: 2000'),  # 60 GiB
        ('model_path', str(tmp_path / 'no_keys.npz'), 'is no placing model'),  # 'internal error'
        ('model_path', str(tmp_path / 'text.npz'), 'PlacementModel.save): not an .npz file'),
        ('model_path', str(tmp_path / 'ten.npz'), 'weighs 10 features, the node computes 145'))
    request = _request()
    with serve(node_module.PlacingNode, 'n_candidates:=50') as served:
        first = served.call(PlanPlacements, 'plan_placements', request)
        for name, value, words in refused:
            result = served.set_parameter(name, value)
            assert not result.successful and words in result.reason, (name, result.reason)
            assert 'pickle' not in result.reason, result.reason   # numpy's advice to unpickle
        again = served.call(PlanPlacements, 'plan_placements', request)
    assert first.success and again.success, (first.message, again.message)
    # the same request, the same answer (a request counter used to reseed every request)
    assert [p.score for p in again.placements] == [p.score for p in first.placements]
    assert [p.pose for p in again.placements] == [p.pose for p in first.placements]
