"""The soak driver (ros2_ws/tools/soak.py): its bookkeeping, and a short run of the whole graph."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from graph_testing import REPO, WORKSPACE

sys.path.insert(0, str(WORKSPACE / 'tools'))
import soak  # noqa: E402


def _fake_proc(root, pid, rss_kib, threads, fds):
    (root / str(pid) / 'fd').mkdir(parents=True)
    (root / str(pid) / 'status').write_text(
        f'Name:\tpython3\nVmPeak:\t  999999 kB\nVmRSS:\t  {rss_kib} kB\nThreads:\t{threads}\n')
    for k in range(fds):
        (root / str(pid) / 'fd' / str(k)).write_text('')


def test_read_proc_reads_rss_threads_and_fds(tmp_path):
    _fake_proc(tmp_path, 42, rss_kib=123456, threads=7, fds=3)
    assert soak.read_proc(42, proc=tmp_path) == {'rss_kib': 123456, 'threads': 7, 'fds': 3}


def test_read_proc_of_a_gone_process_raises_process_lookup_error(tmp_path):
    with pytest.raises(ProcessLookupError, match='no process 43'):
        soak.read_proc(43, proc=tmp_path)


def test_read_proc_of_this_process_is_plausible():
    here = soak.read_proc(os.getpid())
    assert here['rss_kib'] > 1000 and here['threads'] >= 1 and here['fds'] >= 3


def _samples(rss_mib, step_s=30.0, fds=20, threads=10):
    return [{'t_s': i * step_s, 'rss_kib': int(r * 1024), 'fds': fds, 'threads': threads}
            for i, r in enumerate(rss_mib)]


def test_node_summary_measures_growth_from_the_first_minute_and_the_second_half_slope():
    # warm-up 100 -> 200 MiB in the first minute, then 1 MiB per 30 s sample = 120 MiB/h
    samples = _samples([100, 150, 200] + [200 + k for k in range(1, 28)])
    calls = [{'sent': 4, 'ok': 3, 'error': 1, 'timeout': 0, 'latencies_s': [1.0, 2.0, 3.0, 10.0]}]
    s = soak.node_summary(samples, calls)
    assert s['rss_1min_mib'] == pytest.approx(200.0, abs=1e-3)
    assert s['rss_end_mib'] == pytest.approx(227.0, abs=1e-3)
    assert s['growth_mib'] == pytest.approx(27.0, abs=1e-3)
    assert s['growth_pct'] == pytest.approx(13.5, abs=1e-3)
    assert s['slope_2nd_half_mib_per_h'] == pytest.approx(120.0, rel=1e-3)
    assert (s['calls'], s['ok'], s['error'], s['unanswered']) == (4, 3, 1, 0)
    assert s['latency_median_s'] == 2.5 and s['latency_max_s'] == 10.0


def test_node_summary_of_a_flat_node_has_no_growth_and_no_calls():
    s = soak.node_summary(_samples([300.0] * 10), [])
    assert s['growth_mib'] == 0.0 and s['slope_2nd_half_mib_per_h'] == pytest.approx(0.0, abs=1e-9)
    assert s['calls'] == 0 and np.isnan(s['latency_median_s'])


def test_node_summary_without_samples_says_so():
    with pytest.raises(ValueError, match='samples: expected at least one'):
        soak.node_summary([], [])


def test_markdown_table_has_a_row_per_node():
    rows = soak.markdown_table({'a_node': soak.node_summary(_samples([10, 10, 12, 14]), []),
                                'b_node': soak.node_summary(_samples([5] * 4, fds=9, threads=3), [
                                    {'sent': 2, 'ok': 1, 'error': 1, 'timeout': 0,
                                     'latencies_s': [0.5, 1.5]}])}).splitlines()
    assert len(rows) == 4 and all(r.count('|') == 10 for r in rows)
    assert rows[2].startswith('| a_node | 12.0 | 14.0 | +2.0 (+16.7 %) | n/a (2nd half under 5 min) |')
    assert '| 9 / 9 | 3 / 3 | 2 / 1 / 1 / 0 | 1.00 / 1.50 |' in rows[3]


def test_markdown_table_of_a_short_run_says_what_it_cannot_measure():
    short = soak.markdown_table({'n': soak.node_summary(_samples([10, 11], step_s=10.0), [])})
    assert '| n | 11.0 (last sample: run under 1 min) | 11.0 |' in short
    long = soak.markdown_table({'n': soak.node_summary(_samples([100, 150, 200] + [200 + k for k in range(1, 28)]), [])})
    assert '| +120.0 |' in long     # 2nd half of 7.5 min: the slope is given


class _Seq:
    def __init__(self, name, frames):
        self.name = name
        self.frames = np.asarray(frames)
        self.joints = np.zeros((len(frames), 15, 3))


def test_edit_target_is_an_object_nothing_rests_on():
    scene = {'furniture': [{'id': 'desk_0', 'support': 'floor'}],
             'objects': [{'id': 'book_0', 'support': 'desk_0'}, {'id': 'mug_0', 'support': 'book_0'}]}
    target = soak.edit_target(json.dumps(scene))
    assert target['id'] == 'mug_0' and json.loads(target['json'])['support'] == 'book_0'
    assert not target['removed']
    assert soak.edit_target(json.dumps(dict(scene, objects=[]))) == {}


def test_skeleton_stream_plays_each_sequence_at_its_frame_times_and_loops():
    stream = soak.SkeletonStream([_Seq('s01_e01', [0, 15, 30]), _Seq('s02_e01', [3, 33])],
                                 history_s=2.0)
    first = stream.due(100.0)
    assert [(f[0], f[2]) for f in first] == [(100.0, 's01_e01_pass0')]
    assert [f[0] for f in stream.due(100.6)] == [100.5]
    # the last frame of a sequence, then the next sequence starts at once, with a person of its own
    assert [(f[0], f[2]) for f in stream.due(101.2)] == [(101.0, 's01_e01_pass0'),
                                                         (101.2, 's02_e01_pass0')]
    assert [f[2] for f in stream.recent] == ['s02_e01_pass0']
    assert [(f[0], f[2]) for f in stream.due(102.4)] == [(102.2, 's02_e01_pass0'),
                                                         (102.4, 's01_e01_pass1')]

    # the history keeps the last history_s of the person now seen
    long = soak.SkeletonStream([_Seq('s03_e01', range(0, 300, 15))], history_s=2.0)
    long.due(100.0)
    assert len(long.due(103.2)) == 6
    assert [f[0] for f in long.recent] == [101.5, 102.0, 102.5, 103.0]


@pytest.mark.integration
def test_a_short_soak_drives_every_node_and_stops_them_cleanly(installed_workspace, tmp_path):
    out = tmp_path / 'soak.json'
    run = subprocess.run(
        [sys.executable, str(WORKSPACE / 'tools' / 'soak.py'), '--duration', '20', '--interval', '5',
         '--place-every', '2', '--anticipate-every', '2', '--arrange-every', '8', '--edit-every', '1',
         '--seed', '0', '--out', str(out)],
        cwd=REPO, capture_output=True, text=True, timeout=240,
        env=dict(os.environ, OPENBLAS_NUM_THREADS='1'))
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    record = json.loads(out.read_text())
    assert set(record['summary']) == set(soak.NODES)
    assert all(how.endswith('(stopped)') for how in record['ended'].values()), record['ended']
    assert all(len(record['samples'][n]) >= 4 for n in soak.NODES)
    placing = record['calls']['plan_placements']
    assert placing['bad_sent'] >= 1 and placing['bad_refused'] == placing['bad_sent']
    assert record['calls']['generate_scene']['ok'] >= 1
    edits = [record['calls'][name] for name in ('remove_object', 'add_object')]
    assert edits[0]['ok'] >= 1 and all(e['error'] == 0 for e in edits), edits
    assert record['topics'].get('segments', 0) >= 1
    if not record['notes']:   # the UTKinect data is there
        assert record['calls']['anticipate']['ok'] >= 1 and record['topics']['skeleton_frames'] > 0
    assert '| placing_node |' in run.stdout
