import argparse
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from perception_node.evaluation import cornell_sanity, feature_stride, segmentation
from perception_node.features import NODE_FEATURE_NAMES

PKG = Path(__file__).resolve().parents[1]


def test_programs_have_help():
    # One interpreter for the four programs (each import of Open3D costs seconds).
    code = ('import runpy, sys\n'
            'for name in ("benchmark", "segmentation", "cornell_sanity", "feature_stride"):\n'
            '    sys.argv = [name, "--help"]\n'
            '    try:\n'
            '        runpy.run_module("perception_node.evaluation." + name, run_name="__main__")\n'
            '    except SystemExit as exc:\n'
            '        assert exc.code in (0, None), (name, exc.code)\n'
            '    print("=== end", name)\n')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, cwd=PKG,
                         timeout=120, env={'PYTHONPATH': str(PKG), 'PATH': '/usr/bin:/bin'})
    assert out.returncode == 0, out.stderr
    for part in out.stdout.split('=== end')[:4]:
        assert '--seed' in part and '--quick' in part


def test_param_overrides_are_typed_and_checked():
    parser = argparse.ArgumentParser()
    got = segmentation._overrides(['absorb_rounds=2', 'cluster_remainder=true',
                                   'angle_threshold_deg=12.5'], parser)
    assert got == {'absorb_rounds': 2, 'cluster_remainder': True, 'angle_threshold_deg': 12.5}
    with pytest.raises(SystemExit):
        segmentation._overrides(['nope=1'], parser)
    with pytest.raises(SystemExit):
        segmentation._overrides(['absorb_rounds=two'], parser)


def test_feature_stride_differences_are_zero_for_the_same_stride_and_grouped():
    from perception_node.box_scenes import render_boxes
    from perception_node.features import node_features

    boxes = [((0.0, -1.0, -0.02), (3.0, 1.0, 0.0), (120, 120, 120)),
             ((1.5, -0.2, 0.0), (1.8, 0.2, 0.4), (200, 30, 30))]
    eye = (0.0, 0.0, 1.2)
    points, rgb, part = render_boxes(boxes, eye, (1.6, 0.0, 0.2), noise=0.002)
    full = node_features(points, part, rgb, eye, stride=1)
    diff, lost = feature_stride.column_differences(full, full)
    assert lost == 0 and diff.shape == (2, 52) and (diff == 0).all()
    strided = node_features(points, part, rgb, eye, stride=2)
    diff, lost = feature_stride.column_differences(full, strided)
    assert lost == 0 and np.isfinite(diff[:, :20]).all()
    table = feature_stride.summarise(diff)
    assert set(table) == set(feature_stride.GROUPS)
    grouped = sum(len(c) for c in feature_stride.GROUPS.values())
    assert grouped == len(NODE_FEATURE_NAMES)       # every column in one group
    extent = diff[:, NODE_FEATURE_NAMES.index('horizontalExtent')]
    assert table['horizontalExtent (m)']['max'] == extent.max() > 0


def test_feature_stride_differences_mark_a_value_missing_at_one_stride():
    from types import SimpleNamespace
    a = SimpleNamespace(segment_ids=np.array([0, 1, 2]), values=np.zeros((3, 52)))
    b = SimpleNamespace(segment_ids=np.array([0, 2]), values=np.zeros((2, 52)))
    a.values[0, 20] = b.values[1, 21] = np.nan          # HOG of no cell at one stride only
    a.values[2, 22] = b.values[1, 22] = np.nan          # and at both
    diff, lost = feature_stride.column_differences(a, b)
    assert lost == 1 and diff[0, 20] == np.inf and diff[1, 21] == np.inf and diff[1, 22] == 0
    hog = feature_stride.summarise(diff)['HOG']
    assert hog['one_sided'] == 2 and hog['identical'] == 0.0 and hog['p95'] == np.inf


def test_feature_stride_refuses_a_stride_of_one(capsys):
    with pytest.raises(SystemExit) as stop:
        feature_stride.main(['--stride', '1'])
    assert stop.value.code == 2 and '--stride: expected an int >= 2' in capsys.readouterr().err


def test_the_defaults_find_each_object_of_the_tabletop_demo_room(capsys):
    # the development check behind the relaxed second pass: the plain pass loses the mug
    from perception_node.pipeline import PerceptionParams
    found = segmentation.tabletop_parts(PerceptionParams())
    assert all(found[name]['segments'] >= 1 for name in ('book_0', 'mug_0', 'box_0')), found
    plain = segmentation.tabletop_parts(PerceptionParams(relaxed_curvature_threshold=0.0,
                                                         absorb_rounds=0))
    assert plain['mug_0'] == dict(points=found['mug_0']['points'], segments=0, covered=0.0)
    assert 'mug_0' in capsys.readouterr().out


def test_compare_flags_medians_inside_the_reference_range():
    rng = np.random.default_rng(0)
    ref = rng.uniform(0.0, 1.0, (100, 52))
    ours = np.full((10, 52), 0.5)
    ours[:, 3] = 5.0
    rows = cornell_sanity.compare(np.array(['wall'] * 100), ref, np.array(['wall'] * 10), ours)
    assert len(rows) == 52
    inside = {r['feature']: r['inside'] for r in rows}
    assert not inside[NODE_FEATURE_NAMES[3]]
    assert sum(inside.values()) == 51
    # Classes with too few segments on either side are left out.
    assert cornell_sanity.compare(np.array(['wall'] * 100), ref, np.array(['wall'] * 3),
                                  ours[:3]) == []


@pytest.mark.data
def test_load_cornell_reads_both_scene_sets():
    data = cornell_sanity.default_data_dir()
    if not (data / 'cornell_rgbd_scenes').is_dir():
        pytest.skip(f'Cornell data not found under {data} (set SHARED_DATA_DIR)')
    names, classes, values = cornell_sanity.load_cornell(data)
    assert names == NODE_FEATURE_NAMES
    assert values.shape == (1108 + 1387, 52)
    assert {'wall', 'floor', 'tableTop'} <= set(classes)
    floor = values[classes == 'floor', NODE_FEATURE_NAMES.index('normal_z')]
    assert np.median(floor) > 0.95
