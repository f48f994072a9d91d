"""The algorithm modules must import without ROS (style: the math never imports rclpy)."""
import importlib
import pkgutil
import subprocess
import sys
from pathlib import Path

import perception_node

# Modules that are allowed to use ROS: the node, its main, the services' QoS, the parameter
# declarations and the message conversions.
ROS_MODULES = {'node', 'run_node', 'service_qos', 'parameter_conversion', 'pointcloud2',
               'segment_conversion', 'marker_conversion'}


def test_algorithm_modules_import_with_rclpy_blocked():
    names = [m.name for m in pkgutil.walk_packages(perception_node.__path__, 'perception_node.')
             if m.name.split('.')[-1] not in ROS_MODULES]
    assert 'perception_node.region_growing' in names
    code = (
        'import sys\n'
        'class Block:\n'
        '    def find_spec(self, name, path=None, target=None):\n'
        '        if name.split(".")[0] in ("rclpy", "sensor_msgs", "std_msgs", "visualization_msgs",'
        ' "scene_interfaces", "geometry_msgs"):\n'
        '            raise ImportError("blocked: " + name)\n'
        'sys.meta_path.insert(0, Block())\n'
        'import importlib\n'
        f'for n in {names!r}:\n'
        '    importlib.import_module(n)\n'
    )
    pkg_root = str(Path(perception_node.__path__[0]).parent)
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            env={'PYTHONPATH': pkg_root, 'PATH': '/usr/bin:/bin'}, timeout=120)
    assert result.returncode == 0, result.stderr
