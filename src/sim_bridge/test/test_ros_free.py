"""The algorithm modules import without ROS: the math stays usable by plain scripts."""
import re
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / 'sim_bridge'
# The ROS layer, as in tests/test_ros_free_algorithms.py: node.py, *_node.py and modules
# with "conversion" or "msgs" in their names.
_ROS_LAYER = re.compile(r'^(node|\w+_node|\w*conversion\w*|\w*msgs\w*)$')
ROS_MODULES = [p.stem for p in PACKAGE.glob('*.py')
               if p.stem != '__init__' and not _ROS_LAYER.match(p.stem)]


def test_algorithm_modules_import_with_rclpy_unimportable():
    assert {'scene_format', 'room_generator', 'world', 'kinect'} <= set(ROS_MODULES)
    code = ('import sys\n'
            'for name in ("rclpy", "sensor_msgs", "std_msgs", "scene_interfaces", "geometry_msgs"):\n'
            '    sys.modules[name] = None\n'
            + ''.join(f'import sim_bridge.{m}\n' for m in ROS_MODULES)
            + 'import sim_bridge.evaluation.benchmark, sim_bridge.evaluation.figures\n'
            'print("ok")\n')
    env_path = str(PACKAGE.parent)
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         env={'PYTHONPATH': env_path, 'PATH': '/usr/bin:/bin'}, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().endswith('ok')
