"""ros2_ws/env.sh: sourced from anywhere, twice, under set -u; loopback discovery always."""
from __future__ import annotations

import os
import subprocess

import pytest

from graph_testing import WORKSPACE

ENV_SH = WORKSPACE / 'env.sh'
pytestmark = pytest.mark.skipif(not (WORKSPACE / '.venv' / 'bin' / 'python').is_file(),
                                reason='no ros2_ws/.venv: run bash ros2_ws/setup.sh')


def _shell(script, shell='bash', cwd='/', **env):
    base = {'HOME': os.environ.get('HOME', '/root'), 'PATH': '/usr/bin:/bin'}
    return subprocess.run([shell, '-c', script], cwd=cwd, env={**base, **env},
                          capture_output=True, text=True, timeout=60)


def test_sourced_twice_under_set_u_from_elsewhere():
    result = _shell(f'set -eu; source {ENV_SH}; source {ENV_SH}; '
                    'echo "$ROS_DOMAIN_ID $ROS_AUTOMATIC_DISCOVERY_RANGE $HH_WORKSPACE"; '
                    'set -o | grep nounset', ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET')
    assert result.returncode == 0, result.stderr
    first, nounset = result.stdout.splitlines()
    assert first == f'40 LOCALHOST {WORKSPACE}'
    assert nounset.split() == ['nounset', 'on']


def test_a_domain_id_already_set_is_kept():
    result = _shell(f'source {ENV_SH}; echo $ROS_DOMAIN_ID', ROS_DOMAIN_ID='66')
    assert result.stdout.split() == ['66'], result.stderr


def test_a_cdpath_does_not_move_the_workspace(tmp_path):
    # A CDPATH entry holding a ros2_ws/ sent cd there: HH_WORKSPACE was '' and env.sh said
    # 'no virtual environment yet'.
    (tmp_path / 'ros2_ws').mkdir()
    result = _shell('source ros2_ws/env.sh; echo "$HH_WORKSPACE"', cwd=WORKSPACE.parent,
                    CDPATH=str(tmp_path))
    assert result.stdout.split() == [str(WORKSPACE)], result.stderr


def test_a_posix_shell_is_told_to_use_bash():
    # dash said 'Bad substitution', then advised running setup.sh.
    result = _shell(f'. {ENV_SH}', shell='sh')
    assert result.returncode == 1
    assert 'source it from bash' in result.stderr and 'setup.sh' not in result.stderr


def test_one_blas_thread_per_process_unless_set():
    assert _shell(f'source {ENV_SH}; echo $OPENBLAS_NUM_THREADS').stdout.split() == ['1']
    kept = _shell(f'source {ENV_SH}; echo $OPENBLAS_NUM_THREADS', OPENBLAS_NUM_THREADS='2')
    assert kept.stdout.split() == ['2'], kept.stderr
