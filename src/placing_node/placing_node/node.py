"""placing_node: learning to place objects stably and sensibly (thesis Ch. 7).

Until its capability lands (issue 7), the node starts, declares its
parameters and answers every service with success=False and a message
saying the capability is not available yet, so that callers can be
written against the final interface now.
"""
from __future__ import annotations

import sys

import rclpy
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from scene_interfaces.srv import PlanPlacements

_PARAMETERS = {
    'model_path': ('', 'Trained placing model (.npz); empty: the model shipped with the package.'),
    'top_k': (5, 'Default number of ranked placements per object (>= 1).'),
    'seed': (0, 'Seed of candidate sampling.'),
}

NOT_AVAILABLE = 'not available yet: placing_node does not implement this service in this release (issue 7)'


class PlacingNode(Node):
    """Declare the parameters and services of placing_node."""

    def __init__(self):
        super().__init__('placing_node')
        for name, (default, description) in _PARAMETERS.items():
            self.declare_parameter(name, default, ParameterDescriptor(description=description))
        self.create_service(PlanPlacements, 'plan_placements', self._not_available)
        self.get_logger().info('started; its services answer "not available yet" until issue 7 lands')

    def _not_available(self, request, response):
        response.success = False
        response.message = NOT_AVAILABLE
        return response


def main(args=None):
    rclpy.init(args=args)
    try:
        node = PlacingNode()
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    except ExternalShutdownException:
        sys.exit(1)
    finally:
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
