"""ilcrf_node: scene labelling and arrangement with hallucinated humans (thesis Ch. 3-5).

Until its capability lands (issue 5), the node starts, declares its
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
from scene_interfaces.srv import ArrangeObjects, LabelScene

_PARAMETERS = {
    'model_path': ('', 'Trained ILCRF model (.npz); empty: the model shipped with the package.'),
    'alpha_h': (1.0, 'Concentration of the Dirichlet process over latent humans (> 0).'),
    'gibbs_sweeps': (100, 'Gibbs sweeps per inference (> 0).'),
    'seed': (0, 'Default seed of the sampler.'),
}

NOT_AVAILABLE = 'not available yet: ilcrf_node does not implement this service in this release (issue 5)'


class IlcrfNode(Node):
    """Declare the parameters and services of ilcrf_node."""

    def __init__(self):
        super().__init__('ilcrf_node')
        for name, (default, description) in _PARAMETERS.items():
            self.declare_parameter(name, default, ParameterDescriptor(description=description))
        self.create_service(LabelScene, 'label_scene', self._not_available)
        self.create_service(ArrangeObjects, 'arrange_objects', self._not_available)
        self.get_logger().info('started; its services answer "not available yet" until issue 5 lands')

    def _not_available(self, request, response):
        response.success = False
        response.message = NOT_AVAILABLE
        return response


def main(args=None):
    rclpy.init(args=args)
    try:
        node = IlcrfNode()
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    except ExternalShutdownException:
        sys.exit(1)
    finally:
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
