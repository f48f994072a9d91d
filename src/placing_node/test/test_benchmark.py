"""The request timing of ``benchmark --large-table`` (docs/results/placing.md, "The node")."""
import subprocess
import sys

import numpy as np
import pytest

from placing_node.cloud_models import area_model_from_cloud
from placing_node.evaluation.benchmark import box_cloud, large_table, time_request
from placing_node.ranking import PlacementModel, RankSettings


def test_the_large_table_is_a_flat_1_m_grid_the_area_model_accepts():
    table = large_table()
    assert table.shape == (39601, 3) and np.all(table[:, 2] == 0.0)
    np.testing.assert_allclose(np.ptp(table, axis=0), (0.99, 0.99, 0.0), atol=1e-12)
    assert len(area_model_from_cloud(table).parts) > 0


def test_a_timed_request_reports_its_three_stages_and_a_box_stays_on_a_table():
    box = box_cloud(np.random.default_rng(0)) + (1.0, 2.0, 0.9)   # the stage centres it
    assert box.shape == (400, 3)
    zero = PlacementModel(np.zeros((1, 145)), [0.0], ['zero'])
    out = time_request(box, large_table(side=41, spacing=0.01), zero, seed=0, top_k=3, max_checks=10,
                       settings=RankSettings(n_candidates=40, reject_colliding=True))
    assert set(out) == {'build_s', 'rank_s', 'check_s', 'simulated', 'stayed'}
    assert all(out[k] > 0 for k in ('build_s', 'rank_s', 'check_s'))
    assert out['stayed'] == 3 and 3 <= out['simulated'] <= 10


def test_large_table_prints_its_ratios_and_refuses_no_repeats():
    run = [sys.executable, '-m', 'placing_node.evaluation.benchmark', '--large-table']
    refused = subprocess.run(run + ['--repeats', '0'], capture_output=True, text=True, timeout=120)
    assert refused.returncode == 2 and refused.stderr.strip().endswith('--repeats: expected >= 1, got 0')
    refused = subprocess.run(run[:-1] + ['--no-area-merge'], capture_output=True, text=True, timeout=120)
    assert refused.returncode == 2 and '--no-area-merge: only with --large-table' in refused.stderr
    proc = subprocess.run(run + ['--quick'], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0].startswith('1 m x 1 m table: 39601 points, 33489 voxels of 5 mm (at most 40000 accepted), '
                               '1 convex parts (area_merge true)')
    header = next(line for line in lines if line.startswith('| object |'))
    assert 'rank / 0.5 s target' in header and 'per simulation / 0.1 s target' in header
    rows = [line.split('|')[1:-1] for line in lines if line.startswith(('| box |', '| plate |'))]
    assert [r[0].strip() for r in rows] == ['box', 'plate']
    for r in rows:
        rank, ratio = float(r[3]), float(r[4])
        assert ratio == pytest.approx(rank / 0.5, abs=0.011)
