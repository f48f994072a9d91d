"""anticipation_node: human activity anticipation with the GP-LCRF (thesis Ch. 6).

Until its capability lands (issue 6), the node starts, declares its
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
from scene_interfaces.srv import Anticipate

_PARAMETERS = {
    'model_path': ('', 'Trained GP-LCRF model (.npz); empty: the model shipped with the package.'),
    'horizon_s': (3.0, 'Default anticipation horizon, seconds (> 0).'),
    'top_k': (3, 'Default number of futures returned (>= 1).'),
    'seed': (0, 'Default seed of the future sampler.'),
}

NOT_AVAILABLE = 'not available yet: anticipation_node does not implement this service in this release (issue 6)'


class AnticipationNode(Node):
    """Declare the parameters and services of anticipation_node."""

    def __init__(self):
        super().__init__('anticipation_node')
        for name, (default, description) in _PARAMETERS.items():
            self.declare_parameter(name, default, ParameterDescriptor(description=description))
        self.create_service(Anticipate, 'anticipate', self._not_available)
        self.get_logger().info('started; its services answer "not available yet" until issue 6 lands')

    def _not_available(self, request, response):
        response.success = False
        response.message = NOT_AVAILABLE
        return response


def main(args=None):
    rclpy.init(args=args)
    try:
        node = AnticipationNode()
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    except ExternalShutdownException:
        sys.exit(1)
    finally:
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
