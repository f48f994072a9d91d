"""Every executable is where `ros2 run` looks, every package is in the ament index."""
from __future__ import annotations

import os
from pathlib import Path

import pytest

PACKAGES = ['perception_node', 'ilcrf_node', 'anticipation_node', 'placing_node', 'sim_bridge']


def _prefixes():
    return [Path(p) for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]


def _prefix_of(pkg):
    for prefix in _prefixes():
        if (prefix / 'share/ament_index/resource_index/packages' / pkg).is_file():
            return prefix
    return None


@pytest.mark.parametrize('pkg', PACKAGES + ['scene_interfaces'])
def test_package_is_in_the_ament_index(installed_workspace, pkg):
    assert _prefix_of(pkg) is not None, f'{pkg} is not in the ament index'


@pytest.mark.parametrize('pkg', PACKAGES)
def test_node_executable_is_where_ros2_run_looks(installed_workspace, pkg):
    executable = _prefix_of(pkg) / 'lib' / pkg / pkg
    assert executable.is_file() and os.access(executable, os.X_OK), executable


@pytest.mark.parametrize('pkg', PACKAGES)
def test_parameter_file_is_installed(installed_workspace, pkg):
    config = _prefix_of(pkg) / 'share' / pkg / 'config' / f'{pkg}.yaml'
    assert config.is_file(), config
    assert 'ros__parameters' in config.read_text()


def test_interfaces_import(installed_workspace):
    from scene_interfaces.action import ExecutePlacements
    from scene_interfaces.msg import HumanPose, SegmentArray, SkeletonFrame
    from scene_interfaces.srv import Anticipate, ArrangeObjects, LabelScene, PlanPlacements

    assert len(HumanPose().joints) == SkeletonFrame.JOINT_COUNT == 15
    assert HumanPose.POSE_TYPE_COUNT == 6
    for interface in (SegmentArray, LabelScene, ArrangeObjects, PlanPlacements, Anticipate,
                      ExecutePlacements):
        assert interface.__name__
