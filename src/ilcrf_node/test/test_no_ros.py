"""The algorithm modules must import without ROS (style.md: the math never imports rclpy)."""

import importlib
import subprocess
import sys

MODULES = ('skeleton', 'poses', 'physics', 'candidates', 'affordance', 'object_relations',
           'crp', 'ilcrf', 'baselines', 'scene_data', 'scene_adapter', 'arrangement_metrics',
           'errors')


def test_algorithm_modules_import_with_rclpy_unimportable():
    code = ('import sys\n'
            'class Block:\n'
            '    def find_spec(self, name, path=None, target=None):\n'
            '        if name.split(".")[0] in ("rclpy",) or name.endswith("_msgs"):\n'
            '            raise ImportError("blocked " + name)\n'
            'sys.meta_path.insert(0, Block())\n'
            + ''.join(f'import ilcrf_node.{m}\n' for m in MODULES))
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         env=None, cwd=None)
    assert out.returncode == 0, out.stderr


def test_modules_exist():
    for m in MODULES:
        assert importlib.import_module(f'ilcrf_node.{m}')
