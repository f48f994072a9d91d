"""The algorithm modules import with rclpy and every message package unavailable.

Convention: the ROS layer of a package is ``node.py``, ``*_node.py``,
``pointcloud2.py``, any module with ``conversion``, ``msgs`` or ``qos`` in its name,
and anything under a ``ros/`` subpackage. Every other module is algorithm
code and must stay importable without ROS.
"""
from __future__ import annotations

import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / 'src'
ROS_LAYER = re.compile(
    r'(^|/)(node|\w+_node|pointcloud2|\w*conversion\w*|\w*msgs\w*|\w*qos\w*)\.py$|(^|/)ros/')


def algorithm_modules():
    """{package directory: [dotted names of its algorithm modules]}."""
    modules = {}
    for pkg_dir in sorted(p for p in SRC.iterdir() if (p / 'setup.py').is_file()):
        names = []
        for path in sorted((pkg_dir / pkg_dir.name).rglob('*.py')):
            rel = path.relative_to(pkg_dir).as_posix()
            if ROS_LAYER.search(rel) or path.name == '__main__.py':
                continue
            name = rel[:-3].replace('/', '.')
            names.append(name[:-len('.__init__')] if name.endswith('.__init__') else name)
        modules[pkg_dir] = names
    return modules


BLOCKER = textwrap.dedent('''
    import importlib, importlib.abc, sys, traceback
    class Blocker(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            top = name.split('.')[0]
            if top in ('rclpy', 'rosidl_runtime_py', 'scene_interfaces') or top.endswith(('_msgs', '_srvs')):
                raise ImportError(f'{name} is blocked: algorithm code must not import ROS')
            return None
    sys.meta_path.insert(0, Blocker())
    failed = 0
    for module in sys.argv[1:]:
        try:
            importlib.import_module(module)
        except Exception:
            failed += 1
            print(f'--- {module}', file=sys.stderr)
            traceback.print_exc()
    sys.exit(1 if failed else 0)
''')

MODULES = algorithm_modules()


@pytest.mark.parametrize('pkg_dir', list(MODULES), ids=[p.name for p in MODULES])
def test_algorithm_modules_import_without_ros(pkg_dir):
    result = subprocess.run([sys.executable, '-c', BLOCKER, *MODULES[pkg_dir]], cwd=pkg_dir,
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-4000:]


def test_blocker_blocks_rclpy():
    result = subprocess.run([sys.executable, '-c', BLOCKER, 'rclpy'],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode != 0 and 'blocked' in result.stderr
