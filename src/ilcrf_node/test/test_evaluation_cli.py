"""The evaluation programs refuse missing inputs at start and make their output folders."""
import subprocess
import sys

import pytest


def _run(module, *args):
    return subprocess.run([sys.executable, '-m', f'ilcrf_node.evaluation.{module}',
                           *map(str, args)], capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize('module, option, how', [
    ('benchmark', '--model', 'make it with: python -m ilcrf_node.evaluation.train_default_model'),
    ('figures', '--model', 'make it with: python -m ilcrf_node.evaluation.train_default_model'),
    ('train_default_model', '--scene-dir', 'a folder of sim_bridge scene JSON files'),
    ('arrangement', '--scene-dir', 'a folder of sim_bridge scene JSON files')])
def test_missing_input_is_refused_in_one_line(module, option, how, tmp_path):
    missing = tmp_path / 'none'
    proc = _run(module, option, missing)
    assert proc.returncode == 2 and 'Traceback' not in proc.stderr
    last = proc.stderr.strip().splitlines()[-1]
    assert f'error: {option} {missing}: no such file or folder ({how}' in last


def test_missing_sweep_json_names_the_sweep_that_makes_it(tmp_path):
    missing = tmp_path / 'k.json'
    proc = _run('figures', '--only-sweeps', '--k-sweep', missing, '--out-dir', tmp_path / 'figs')
    assert proc.returncode == 2 and 'Traceback' not in proc.stderr
    assert proc.stderr.strip().splitlines()[-1].endswith(
        f'(make it with: python -m ilcrf_node.evaluation.arrangement --sweep K --out {missing})')
    assert not (tmp_path / 'figs').exists()


def test_derive_poses_refuses_a_missing_data_dir(tmp_path):
    proc = _run('derive_poses', '--data-dir', tmp_path / 'none', '--out', tmp_path / 'p.npz')
    assert proc.returncode == 2 and 'Traceback' not in proc.stderr
    assert f'--data-dir {tmp_path / "none"}: no utkinect/' in proc.stderr.strip().splitlines()[-1]


def test_output_folder_is_made_before_the_work(tmp_path):
    # an empty scene folder is refused only when the rooms are loaded, after the start-up checks
    (tmp_path / 'scenes').mkdir()
    out = tmp_path / 'not' / 'yet' / 'arrangement.json'
    proc = _run('arrangement', '--scene-dir', tmp_path / 'scenes', '--out', out)
    assert proc.returncode != 0 and 'no *.json scene files' in proc.stderr
    assert out.parent.is_dir()
