"""The algorithm modules import without ROS: the math stays usable by plain scripts."""
import re
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / 'placing_node'
_ROS_LAYER = re.compile(r'^(node|\w+_node|\w*conversion\w*|\w*msgs\w*)$')
MODULES = [p.stem for p in PACKAGE.glob('*.py') if p.stem != '__init__' and not _ROS_LAYER.match(p.stem)]


def test_algorithm_modules_import_with_rclpy_unimportable():
    assert {'features', 'svm', 'labeller', 'ranking', 'candidates'} <= set(MODULES)
    evaluation = [p.stem for p in (PACKAGE / 'evaluation').glob('*.py') if p.stem != '__init__']
    code = ('import sys\n'
            'for name in ("rclpy", "sensor_msgs", "std_msgs", "scene_interfaces", "geometry_msgs"):\n'
            '    sys.modules[name] = None\n'
            + ''.join(f'import placing_node.{m}\n' for m in MODULES)
            + ''.join(f'import placing_node.evaluation.{m}\n' for m in evaluation)
            + 'print("ok")\n')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         env={'PYTHONPATH': str(PACKAGE.parent), 'PATH': '/usr/bin:/bin'}, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().endswith('ok')
