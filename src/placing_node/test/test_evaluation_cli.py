"""The evaluation programs refuse missing inputs at start and make their output folders."""
import subprocess
import sys

import pytest

BUILD = 'make it with: python -m placing_node.evaluation.build_dataset'


def _run(module, *args):
    return subprocess.run([sys.executable, '-m', f'placing_node.evaluation.{module}',
                           *map(str, args)], capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize('module, recipe', [('saved_model', '--seed 0 --per-split 900'),
                                            ('learning', '--seed 0'), ('robot', '--seed 0'),
                                            ('train_model', '--seed 0'),
                                            ('neno_diagnosis', '--seed 1 --per-split 300'),
                                            ('perfect_clouds', '--seed 1 --per-split 300'),
                                            ('figures', '--seed 0')])
def test_missing_data_set_is_refused_in_one_line(module, recipe, tmp_path):
    missing = tmp_path / 'ds.npz'
    proc = _run(module, '--data', missing, '--out', tmp_path / 'new' / 'out.json')
    assert proc.returncode == 2 and 'Traceback' not in proc.stderr
    assert proc.stderr.strip().splitlines()[-1].endswith(
        f'error: --data {missing}: no such file or folder ({BUILD} {recipe} --out {missing})')
    assert not (tmp_path / 'new').exists()


def test_missing_model_names_train_model(tmp_path):
    missing = tmp_path / 'model.npz'
    proc = _run('robot', '--model', missing)
    assert proc.returncode == 2 and 'Traceback' not in proc.stderr
    assert proc.stderr.strip().splitlines()[-1].endswith(
        f'--model {missing}: no such file or folder (make it with: python -m '
        f'placing_node.evaluation.train_model --out {missing})')


def test_output_folder_is_made_before_the_work(tmp_path):
    # unknown --pairs are refused after the start-up checks of the output
    out = tmp_path / 'not' / 'yet' / 'cloud_check.json'
    proc = _run('cloud_check', '--pairs', 'no|such', '--out', out)
    assert proc.returncode == 2 and "unknown pairs ['no|such']" in proc.stderr
    assert out.parent.is_dir()
