"""Bags the tools write carry the type hashes a Jazzy install computes for the same types.

``bag.py`` and ``anticipation_node.bag_export`` register ``scene_interfaces`` from its ``.msg``
files and take the standard types from rosbags' Jazzy typestore; the metadata then names each
topic's RIHS01 type hash. ``rosidl`` writes the hash of every built type into
``share/<pkg>/msg/<Type>.json``: the two must agree, or a bag would describe another type than
the one ``ros2 bag play`` publishes.
"""
from __future__ import annotations

import ast
import importlib.util
import json
import os
import sys
from pathlib import Path

import pytest
import yaml

from graph_testing import RUNNER

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(RUNNER.parent))
spec = importlib.util.spec_from_file_location('bag_tool', RUNNER.parent / 'bag.py')
bag_tool = importlib.util.module_from_spec(spec)
spec.loader.exec_module(bag_tool)


def built_hash(msgtype: str) -> str:
    """The RIHS01 hash rosidl computed for pkg/msg/Type, from an install prefix."""
    pkg, _, name = msgtype.split('/')
    prefixes = os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) + [sys.prefix]
    for prefix in filter(None, prefixes):
        path = Path(prefix) / 'share' / pkg / 'msg' / f'{name}.json'
        if path.is_file():
            hashes = json.loads(path.read_text())['type_hashes']
            return next(h['hash_string'] for h in hashes if h['type_name'] == msgtype)
    raise LookupError(f'no built type description of {msgtype}')


def message_types_the_nodes_use() -> set:
    """pkg/msg/Type of every message class the packages' modules import."""
    types = set()
    for path in REPO.glob('src/*/*/**/*.py'):
        for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.endswith('.msg'):
                types |= {f"{node.module.split('.')[0]}/msg/{a.name}" for a in node.names}
    return types


def test_the_workspace_messages_hash_as_built(installed_workspace):
    names = sorted(p.stem for p in (REPO / 'src/scene_interfaces/msg').glob('*.msg'))
    msgtypes = [f'scene_interfaces/msg/{n}' for n in names]
    assert msgtypes
    store = bag_tool.typestore_for(msgtypes)
    differ = {t for t in msgtypes if store.hash_rihs01(t) != built_hash(t)}
    assert not differ, f'rosbags hashes these differently from rosidl: {differ}'


def test_the_standard_messages_the_nodes_use_hash_as_jazzy_built_them():
    used = {t for t in message_types_the_nodes_use() if not t.startswith('scene_interfaces/')}
    assert 'sensor_msgs/msg/PointCloud2' in used
    store = bag_tool.typestore_for(sorted(used))
    differ = {t for t in used if store.hash_rihs01(t) != built_hash(t)}
    assert not differ, f'rosbags Jazzy typestore hashes these differently: {differ}'


def test_an_exported_skeleton_bag_is_one_jazzy_reads(installed_workspace, tmp_path):
    """A bag written by bag_export (a short synthetic sequence: no shared data needed)."""
    import numpy as np
    from anticipation_node.bag_export import export_sequences
    from anticipation_node.utkinect import Sequence
    sequence = Sequence(name='s99_e01', subject=99, frames=np.array([10, 12, 14]),
                        joints=np.random.default_rng(0).normal(size=(3, 15, 3)), actions=())
    bag = tmp_path / 'skeletons'
    assert export_sequences([sequence], bag) == 3
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    # Jazzy's rosbag2 (0.26) writes version 9 and reads every earlier one; mcap is its default
    assert info['version'] in (8, 9) and info['storage_identifier'] == 'mcap'
    for topic in info['topics_with_message_count']:
        meta = topic['topic_metadata']
        assert meta['serialization_format'] == 'cdr'
        assert meta['type_description_hash'] == built_hash(meta['type'])
        # v9 stores the offered QoS as a list, v8 as a YAML string (rosbag2's metadata_io)
        assert isinstance(meta['offered_qos_profiles'], list if info['version'] >= 9 else str)
