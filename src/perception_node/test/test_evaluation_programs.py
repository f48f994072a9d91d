import argparse
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from perception_node.evaluation import cornell_sanity, segmentation
from perception_node.features import NODE_FEATURE_NAMES

PKG = Path(__file__).resolve().parents[1]


def test_programs_have_help():
    # One interpreter for the three programs (each import of Open3D costs seconds).
    code = ('import runpy, sys\n'
            'for name in ("benchmark", "segmentation", "cornell_sanity"):\n'
            '    sys.argv = [name, "--help"]\n'
            '    try:\n'
            '        runpy.run_module("perception_node.evaluation." + name, run_name="__main__")\n'
            '    except SystemExit as exc:\n'
            '        assert exc.code in (0, None), (name, exc.code)\n'
            '    print("=== end", name)\n')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, cwd=PKG,
                         timeout=120, env={'PYTHONPATH': str(PKG), 'PATH': '/usr/bin:/bin'})
    assert out.returncode == 0, out.stderr
    for part in out.stdout.split('=== end')[:3]:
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
