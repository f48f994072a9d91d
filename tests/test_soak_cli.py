"""The soak driver refuses a missing launch file at start, in one line (exit code 2)."""
from __future__ import annotations

import subprocess
import sys

from graph_testing import WORKSPACE


def test_missing_launch_file_is_refused_before_any_node_starts(tmp_path):
    missing = tmp_path / 'none.launch.yaml'
    proc = subprocess.run([sys.executable, str(WORKSPACE / 'tools' / 'soak.py'), '--launch-file',
                           str(missing), '--out', str(tmp_path / 'soak.json')],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and 'Traceback' not in proc.stderr
    assert f'error: --launch-file {missing}: no such file' in proc.stderr.strip().splitlines()[-1]
    assert not (tmp_path / 'soak.log').exists()  # no runner was started
