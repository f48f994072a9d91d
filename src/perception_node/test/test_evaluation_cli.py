"""Start-up checks of the evaluation programs (perception_node.evaluation.cli) and their use."""
import argparse
import os
import subprocess
import sys

import pytest

from perception_node.evaluation.cli import prepare_output, require_input, require_shared_data


def _parser():
    return argparse.ArgumentParser(prog='prog')


def _refusal(capsys, call):
    """Exit code and the one stderr line of ``call``, which must end the program."""
    with pytest.raises(SystemExit) as exc:
        call()
    lines = [ln for ln in capsys.readouterr().err.splitlines() if 'error:' in ln]
    assert len(lines) == 1
    return exc.value.code, lines[0]


def test_require_input_names_the_option_the_path_and_how_to_get_it(tmp_path, capsys):
    missing = tmp_path / 'none.npz'
    code, line = _refusal(capsys, lambda: require_input(_parser(), '--data', missing,
                                                        'make it with: python -m x'))
    assert code == 2 and f'--data {missing}: no such file' in line and 'python -m x' in line
    (tmp_path / 'there.npz').write_bytes(b'')
    assert require_input(_parser(), '--data', tmp_path / 'there.npz', 'x') == tmp_path / 'there.npz'


def test_require_shared_data_names_the_missing_part_and_the_readme(tmp_path, capsys):
    (tmp_path / 'utkinect').mkdir()
    code, line = _refusal(capsys, lambda: require_shared_data(_parser(), tmp_path, 'utkinect',
                                                              'cad120/boxes.json.gz'))
    assert code == 2 and f'--data-dir {tmp_path}: no cad120/boxes.json.gz' in line
    assert 'shared/data/README.md' in line
    assert require_shared_data(_parser(), tmp_path, 'utkinect') == tmp_path


def test_prepare_output_makes_the_folder_before_the_work(tmp_path):
    out = tmp_path / 'a' / 'b' / 'result.json'
    assert prepare_output(_parser(), '--out', str(out)) == out
    assert out.parent.is_dir() and not out.exists()
    assert prepare_output(_parser(), '--out', None) is None
    prepare_output(_parser(), '--figures-dir', tmp_path / 'figs', folder=True)
    assert (tmp_path / 'figs').is_dir()


def test_prepare_output_refuses_what_cannot_be_written(tmp_path, capsys):
    blocker = tmp_path / 'file'
    blocker.write_text('')
    code, line = _refusal(capsys, lambda: prepare_output(_parser(), '--out', blocker / 'x.json'))
    assert code == 2 and f'--out {blocker / "x.json"}: cannot create the folder {blocker}' in line
    code, line = _refusal(capsys, lambda: prepare_output(_parser(), '--out', tmp_path))
    assert code == 2 and 'is a folder' in line
    if os.geteuid() != 0:  # root writes anywhere
        ro = tmp_path / 'ro'
        ro.mkdir(mode=0o500)
        code, line = _refusal(capsys, lambda: prepare_output(_parser(), '--out', ro / 'x.json'))
        assert code == 2 and 'not writable' in line


def test_cornell_sanity_refuses_a_missing_data_dir_in_one_line(tmp_path):
    proc = subprocess.run([sys.executable, '-m', 'perception_node.evaluation.cornell_sanity',
                           '--data-dir', str(tmp_path / 'none'), '--json',
                           str(tmp_path / 'new' / 'c.json')],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and 'Traceback' not in proc.stderr
    assert proc.stderr.strip().splitlines()[-1].endswith(
        'cornell_rgbd_scenes/labels.txt there (the shared real data sets; see '
        '../shared/data/README.md, or set --data-dir / $SHARED_DATA_DIR)')
    assert str(tmp_path / 'none') in proc.stderr
    assert not (tmp_path / 'new').exists()  # refused before anything was made
