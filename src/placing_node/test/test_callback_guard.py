"""An unexpected exception in plan_placements, or in the parameter check, is answered and the
node keeps serving.

The node runs in this process as its ``main`` runs it and is called over DDS (loopback) by
a client of its own context (``tests/service_testing.py``).
"""
import sys
from pathlib import Path

import numpy as np
import pytest

rclpy = pytest.importorskip('rclpy', reason='ROS 2 is not importable: source ros2_ws/env.sh')
node_module = pytest.importorskip('placing_node.node',
                                  reason='scene_interfaces not importable: source ros2_ws/env.sh')

sys.path.append(str(Path(__file__).resolve().parents[3] / 'tests'))
from service_testing import (INJECTED_PARAMETER_BUG, injected_bug, raise_once,  # noqa: E402
                             serve)


def test_an_unexpected_error_is_answered_and_the_next_request_served(monkeypatch):
    from scene_interfaces.msg import PlacingItem
    from scene_interfaces.srv import PlanPlacements

    from placing_node.conversion import points_to_cloud
    grid = np.arange(-0.2, 0.2001, 0.01)
    xx, yy = np.meshgrid(grid, grid)
    table = np.column_stack([xx.ravel(), yy.ravel(), np.full(xx.size, 0.7)])
    rng = np.random.default_rng(2)
    box = rng.uniform(-1, 1, (400, 3))
    box[np.arange(400), rng.integers(0, 3, 400)] = rng.choice([-1.0, 1.0], 400)  # on its faces
    box = box * (0.04, 0.03, 0.02) + (1.0, 2.0, 0.9)
    request = PlanPlacements.Request(
        top_k=3, objects=[PlacingItem(id='o0', item_class='box', cloud=points_to_cloud(box))],
        areas=[PlacingItem(id='a0', item_class='table', cloud=points_to_cloud(table))])
    with serve(node_module.PlacingNode, 'n_candidates:=50') as served:
        good = served.call(PlanPlacements, 'plan_placements', request)
        assert good.success and len(good.placements) == 3, good.message
        # cloud_points, not rank_and_screen: the node answers a RuntimeError of the latter itself
        monkeypatch.setattr(node_module, 'cloud_points', raise_once(node_module.cloud_points))
        bad = served.call(PlanPlacements, 'plan_placements', request)
        assert not bad.success and not bad.placements
        assert bad.message.startswith('internal error in plan_placements: RuntimeError: '
                                      'injected bug')
        again = served.call(PlanPlacements, 'plan_placements', request)
    # a full answer
    assert again.success and len(again.placements) == 3, again.message


def test_an_unexpected_error_in_the_parameter_check_refuses_the_change(monkeypatch):
    with serve(node_module.PlacingNode) as served:
        top_k = served.node.config.top_k
        real = node_module._config_from
        monkeypatch.setattr(node_module, '_config_from', injected_bug)
        refused = served.set_parameter('top_k', top_k + 2)
        assert not refused.successful
        assert refused.reason.startswith(INJECTED_PARAMETER_BUG), refused.reason
        assert served.node.get_parameter('top_k').value == top_k
        monkeypatch.setattr(node_module, '_config_from', real)
        accepted = served.set_parameter('top_k', top_k + 2)
    assert accepted.successful, accepted.reason
    assert served.node.config.top_k == top_k + 2
