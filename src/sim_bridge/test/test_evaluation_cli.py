"""sim_bridge.evaluation.figures makes its output folder and refuses one it cannot make."""
import subprocess
import sys


def _figures(*args):
    return subprocess.run([sys.executable, '-m', 'sim_bridge.evaluation.figures',
                           *map(str, args)], capture_output=True, text=True, timeout=120)


def test_an_output_folder_that_cannot_be_made_is_refused_in_one_line(tmp_path):
    blocker = tmp_path / 'file'
    blocker.write_text('')
    proc = _figures('--out', blocker / 'f.png')
    assert proc.returncode == 2 and 'Traceback' not in proc.stderr
    assert proc.stderr.strip().splitlines()[-1].startswith(
        f'python -m sim_bridge.evaluation.figures: error: --out {blocker / "f.png"}: cannot '
        f'create the folder {blocker}')


def test_the_output_folder_is_made(tmp_path):
    out = tmp_path / 'not' / 'yet' / 'rooms.png'
    proc = _figures('--quick', '--out', out)
    assert proc.returncode == 0, proc.stderr
    assert out.stat().st_size > 0
