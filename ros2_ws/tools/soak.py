#!/usr/bin/env python3
"""Soak test of the whole graph: keep every node busy and watch memory and handles.

Starts ``scene_graph.launch.yaml`` with the project's launch runner (its node
output goes to ``--log``), then for ``--duration`` seconds uses the graph the
way a user would:

- ``sim_bridge`` publishes its camera at the launch file's ``rate_hz`` and
  ``perception_node`` segments every cloud (the driver counts the
  ``camera/camera_info`` and ``segments`` messages that arrive);
- ``anticipation_node`` hears a continuous stream of real UTKinect skeletons
  on ``skeleton_frames`` (every sequence in turn, at its own frame times, a
  new ``person_id`` per pass; skipped, and said so, without the shared data;
  the ``anticipations`` it publishes are counted), and ``anticipate`` is
  called every ``--anticipate-every`` s with the last 2 s of that stream;
- ``placing_node``'s ``plan_placements`` with ``check_stability`` is called
  every ``--place-every`` s with simulated-Kinect clouds of object/area pairs
  of the thesis's data set taken in turn; one request in five (the second, the
  seventh, ...) is bad, alternately an empty object cloud and an all-NaN one,
  and must be answered with ``success=False``;
- every ``--arrange-every`` s, ``sim_bridge``'s ``generate_scene`` makes a room
  (the four room types in turn, a new layout seed each time; the camera then
  shows it) and ``ilcrf_node`` arranges objects in it, through the
  ``arrange_objects`` service and the ``arrange_objects`` action (feedback
  after every Gibbs sweep, counted) in turn;
- every ``--edit-every`` s an object of the current room that nothing rests on
  is removed (``remove_object``), and the next time added again (``add_object``);
- every ``--interval`` s each node process's RSS (``VmRSS``), thread count
  (``/proc/<pid>/status``) and open file descriptors (``/proc/<pid>/fd``) are
  sampled.

Every service call is timed.  At the end every node is stopped through the
runner (SIGTERM: SIGINT to the nodes, then SIGTERM, then SIGKILL after grace
periods), the record is written to ``--out`` (JSON) and a Markdown table per
node is printed.  The exit code is 0 if every node lived to the end and
stopped cleanly, every bad request was refused and no call went unanswered,
1 otherwise (the table is printed all the same), 2 if the graph did not come
up within ``--startup-timeout``.

Usage (from the repository root)::

    source ros2_ws/env.sh && export ROS_DOMAIN_ID=81    # a domain of your own
    OPENBLAS_NUM_THREADS=1 nice -n 10 python ros2_ws/tools/soak.py \\
        --duration 900 --interval 30 --seed 0 --out out/soak.json
"""
from __future__ import annotations

import argparse
import json
import math
import os
import signal
import statistics
import subprocess
import sys
import time
from collections import Counter, deque
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from arguments import positive, seconds, seconds_or_zero

TOOLS = Path(__file__).resolve().parent
WORKSPACE = TOOLS.parent
NODES = ('sim_bridge', 'perception_node', 'ilcrf_node', 'anticipation_node', 'placing_node')
# which node answers each service the driver calls
SERVICE_NODE = {'generate_scene': 'sim_bridge', 'remove_object': 'sim_bridge', 'add_object': 'sim_bridge',
                'arrange_objects': 'ilcrf_node',
                'arrange_objects action': 'ilcrf_node', 'anticipate': 'anticipation_node',
                'plan_placements': 'placing_node'}
ROOM_TYPES = ('office', 'kitchen', 'living_room', 'bedroom')
ROOM_OBJECTS = {'office': ('monitor', 'keyboard', 'mouse', 'book'),
                'kitchen': ('dishware', 'pan', 'utensil', 'food'),
                'living_room': ('tv', 'remote_control', 'cushion', 'book'),
                'bedroom': ('desk_light', 'book', 'phone', 'shoe')}
# object/area pairs of the thesis's data set (catalog.PAIRS), taken in turn by plan_placements
PLACING_PAIRS = (('martini_glass', 'rack3'), ('plate', 'rack1'), ('mug', 'flat'),
                 ('bowl', 'rack2'), ('spoon', 'pen_holder'), ('candy_cane', 'hook'))
MIB = 1024.0  # KiB per MiB


# --------------------------------------------------------------------------- process sampling

def read_proc(pid: int, proc: Path = Path('/proc')) -> dict:
    """Resident memory, threads and open file descriptors of one process.

    Parameters
    ----------
    pid : int
        Process id.
    proc : Path
        Mount point of procfs (a directory of the same layout in tests).

    Returns
    -------
    dict with ``rss_kib`` (int, KiB, ``VmRSS``), ``threads`` (int) and
    ``fds`` (int, entries of ``/proc/<pid>/fd``).

    Raises
    ------
    ProcessLookupError
        If the process does not exist (any more).
    """
    base = proc / str(pid)
    try:
        status = (base / 'status').read_text()
        fds = len(os.listdir(base / 'fd'))
    except FileNotFoundError as exc:
        raise ProcessLookupError(f'no process {pid}') from exc
    values = {}
    for line in status.splitlines():
        key, _, rest = line.partition(':')
        if key in ('VmRSS', 'Threads'):
            values[key] = int(rest.split()[0])
    if 'VmRSS' not in values or 'Threads' not in values:
        raise ProcessLookupError(f'process {pid} has no VmRSS/Threads (a zombie?)')
    return {'rss_kib': values['VmRSS'], 'threads': values['Threads'], 'fds': fds}


def _slope_mib_per_h(samples) -> float:
    """Least-squares slope of RSS over time, MiB per hour; NaN with fewer than 3 samples."""
    if len(samples) < 3:
        return float('nan')
    t = np.array([s['t_s'] for s in samples]) / 3600.0
    rss = np.array([s['rss_kib'] for s in samples]) / MIB
    if np.ptp(t) == 0.0:
        return float('nan')
    return float(np.polyfit(t, rss, 1)[0])


#: Seconds of warm-up before RSS growth is measured (imports, models, first requests).
WARMUP_S = 60.0
#: Shortest second half of a run whose RSS slope is reported (shorter ones extrapolate noise).
MIN_SLOPE_SPAN_S = 300.0


def node_summary(samples, calls, warmup_s: float = WARMUP_S) -> dict:
    """Growth of one node over a soak.

    Parameters
    ----------
    samples : list of dict
        ``{'t_s', 'rss_kib', 'threads', 'fds'}`` in time order (seconds since
        the soak started).
    calls : list of dict
        Stats of the services this node answered (see :class:`CallStats`).
    warmup_s : float
        RSS growth is measured from the first sample at or after this time,
        s (import and first-request warm-up excluded).

    Returns
    -------
    dict: RSS at ``warmup_s`` and at the end (MiB), growth (MiB, %), the
    RSS slope over the second half of the run (MiB/h), fds and threads at
    start and end, calls made / answered ok / answered error / unanswered,
    and median / max latency (s).
    """
    if not samples:
        raise ValueError('samples: expected at least one sample of the node, got none')
    after = [s for s in samples if s['t_s'] >= warmup_s] or samples[-1:]
    base, end = after[0], samples[-1]
    t_half = samples[-1]['t_s'] / 2.0
    latencies = [x for c in calls for x in c['latencies_s']]
    growth = (end['rss_kib'] - base['rss_kib']) / MIB
    return {
        'rss_1min_mib': base['rss_kib'] / MIB, 'rss_end_mib': end['rss_kib'] / MIB,
        'rss_1min_t_s': base['t_s'], 'growth_mib': growth,
        'growth_pct': 100.0 * growth / (base['rss_kib'] / MIB) if base['rss_kib'] else float('nan'),
        'slope_2nd_half_mib_per_h': _slope_mib_per_h([s for s in samples if s['t_s'] >= t_half]),
        'slope_span_s': samples[-1]['t_s'] - min((s['t_s'] for s in samples if s['t_s'] >= t_half),
                                                 default=samples[-1]['t_s']),
        'fds_start': samples[0]['fds'], 'fds_end': end['fds'],
        'threads_start': samples[0]['threads'], 'threads_end': end['threads'],
        'calls': sum(c['sent'] for c in calls), 'ok': sum(c['ok'] for c in calls),
        'error': sum(c['error'] for c in calls), 'unanswered': sum(c['timeout'] for c in calls),
        'latency_median_s': statistics.median(latencies) if latencies else float('nan'),
        'latency_max_s': max(latencies) if latencies else float('nan'),
    }


def markdown_table(summaries: dict) -> str:
    """One Markdown row per node of :func:`node_summary` results, by node name."""
    head = ('| node | RSS at 1 min (MiB) | RSS at end (MiB) | growth (MiB, %) | slope, 2nd half (MiB/h) '
            '| fds start/end | threads start/end | calls made / ok / error / unanswered '
            '| latency median / max (s) |')
    rows = [head, '|' + '---|' * 9]
    for name, s in summaries.items():
        calls = (f"{s['calls']} / {s['ok']} / {s['error']} / {s['unanswered']}" if s['calls'] else
                 'no service calls')
        latency = (f"{s['latency_median_s']:.2f} / {s['latency_max_s']:.2f}" if s['calls'] else '')
        # a run shorter than the warm-up has its last sample as the base; a slope over a
        # second half of seconds extrapolated to an hour says nothing
        base = f"{s['rss_1min_mib']:.1f}" + ('' if s['rss_1min_t_s'] >= WARMUP_S else
                                             ' (last sample: run under 1 min)')
        slope = (f"{s['slope_2nd_half_mib_per_h']:+.1f}" if s.get('slope_span_s', 0.0) >= MIN_SLOPE_SPAN_S
                 else f'n/a (2nd half under {MIN_SLOPE_SPAN_S / 60:g} min)')
        rows.append(f"| {name} | {base} | {s['rss_end_mib']:.1f} | "
                    f"{s['growth_mib']:+.1f} ({s['growth_pct']:+.1f} %) | "
                    f"{slope} | {s['fds_start']} / {s['fds_end']} | "
                    f"{s['threads_start']} / {s['threads_end']} | {calls} | {latency} |")
    return '\n'.join(rows)


@dataclass
class CallStats:
    """What happened to the calls of one service."""

    sent: int = 0
    ok: int = 0
    error: int = 0
    timeout: int = 0
    bad_sent: int = 0
    bad_refused: int = 0
    bad_accepted: int = 0
    latencies_s: list = field(default_factory=list)
    messages: Counter = field(default_factory=Counter)

    def as_dict(self) -> dict:
        out = {k: v for k, v in self.__dict__.items() if k != 'messages'}
        out['error_messages'] = dict(self.messages.most_common(20))
        return out


# --------------------------------------------------------------------------- the graph

class Graph:
    """The launch runner as a child process, its output in a log file."""

    def __init__(self, launch_file: Path, arguments, log_path: Path):
        self.log_path = log_path
        self._log = open(log_path, 'wb')
        self.process = subprocess.Popen(
            [sys.executable, str(TOOLS / 'launch_runner.py'), str(launch_file), *arguments],
            stdout=self._log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
            start_new_session=True)

    def _lines(self):
        self._log.flush()
        return self.log_path.read_text(errors='replace').splitlines()

    def pids(self) -> dict:
        """Node name -> pid, as the runner printed them."""
        out = {}
        for line in self._lines():
            if line.startswith('[launch] started ') and '(pid ' in line:
                name = line[len('[launch] started '):].split(' ', 1)[0]
                out[name] = int(line.split('(pid ')[1].split(')')[0])
        return out

    def stop(self, timeout: float = 60.0) -> dict:
        """SIGTERM to the runner; node name -> how it ended, from the runner's last lines."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
        try:
            self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(self.process.pid, signal.SIGKILL)
            self.process.wait()
        self._log.close()
        ended = {}
        for line in self.log_path.read_text(errors='replace').splitlines():
            if line.startswith('[launch] ') and ' exited with code ' in line:
                name, rest = line[len('[launch] '):].split(' exited with code ', 1)
                ended[name] = rest
        return ended


# --------------------------------------------------------------------------- the driver

def _perceived_pairs(seed: int):
    """Simulated-Kinect clouds (n, 3) m of each PLACING_PAIRS object and area, by name."""
    from placing_node.dataset import perceive_all
    return perceive_all(np.random.default_rng([seed, 1]), pairs=PLACING_PAIRS)


class SkeletonStream:
    """UTKinect sequences replayed one after another at their own frame times."""

    def __init__(self, sequences, history_s: float = 2.0):
        self.sequences = sequences
        self.history_s = history_s
        self.recent = deque()  # (stamp_s, joints (15, 3) m, person_id), the last history_s
        self._seq = -1
        self._pass = -1   # the first sequence starts pass 0
        self._start = 0.0
        self._next = 0

    def due(self, now_s: float):
        """Frames due by ``now_s`` (wall-clock seconds): list of (stamp_s, joints, person_id)."""
        out = []
        while True:
            if self._seq < 0 or self._next >= len(self.sequences[self._seq].frames):
                self._seq = (self._seq + 1) % len(self.sequences)
                self._pass += self._seq == 0
                self._start, self._next = now_s, 0
            seq = self.sequences[self._seq]
            t = (seq.frames[self._next] - seq.frames[0]) / 30.0
            if self._start + t > now_s:
                break
            # stamped at its scheduled time: stamps keep the sequence's spacing however late the loop is
            frame = (float(self._start + t), seq.joints[self._next], f'{seq.name}_pass{self._pass}')
            out.append(frame)
            self.recent.append(frame)
            self._next += 1
        while self.recent and (self.recent[-1][2] != self.recent[0][2]
                               or self.recent[0][0] < now_s - self.history_s):
            self.recent.popleft()
        return out


def edit_target(scene_json: str) -> dict:
    """The first object of a scene (JSON) that nothing rests on: ``{'id', 'json', 'removed'}``.

    Empty if every object carries another (or there are none).
    """
    scene = json.loads(scene_json)
    supports = {item['support'] for item in scene['furniture'] + scene['objects']}
    for obj in scene['objects']:
        if obj['id'] not in supports:
            return {'id': obj['id'], 'json': json.dumps(obj), 'removed': False}
    return {}


def _subsample(points, rng, keep: float = 0.9):
    """A random ``keep`` fraction of the rows of points (n, 3): each request's cloud is new."""
    return points[rng.random(len(points)) < keep]


class ServiceCall:
    """One request to a service client in flight."""

    def __init__(self, client, request):
        self.client = client
        self.future = client.call_async(request)

    def answer(self):
        """The response (``success``, ``message``), or None while it has not come."""
        return self.future.result() if self.future.done() else None

    def abandon(self):
        """Stop waiting for it."""
        self.client.remove_pending_request(self.future)


class ActionCall:
    """One goal to an action client in flight: accepted, then its result; counts feedback."""

    def __init__(self, client, goal, feedback: Counter, name: str):
        self.client = client
        self.goal_future = client.send_goal_async(
            goal, feedback_callback=lambda _fb: feedback.update([f'{name} feedback']))
        self.result_future = None
        self.goal_handle = None

    def answer(self):
        """The result (``success``, ``message``), or None while it has not come."""
        if self.result_future is None:
            if not self.goal_future.done():
                return None
            self.goal_handle = self.goal_future.result()
            if not self.goal_handle.accepted:
                return _Refusal('goal rejected')
            self.result_future = self.goal_handle.get_result_async()
        return self.result_future.result().result if self.result_future.done() else None

    def abandon(self):
        """Cancel the goal if it was accepted."""
        if self.goal_handle is not None and self.goal_handle.accepted:
            self.goal_handle.cancel_goal_async()


@dataclass
class _Refusal:
    """A refusal in the shape of a response (a rejected goal has no result)."""

    message: str
    success: bool = False


def _wait_until_ready(node, graph, clients, action, opts) -> dict:
    """Spin until every node has started, every service and the action server are there (the
    anticipation model loaded); the node pids. RuntimeError after ``opts.startup_timeout`` s."""
    import rclpy

    ready_by = time.monotonic() + opts.startup_timeout
    pids = {}

    def all_ready():
        return (set(pids) == set(NODES) and action.server_is_ready()
                and all(c.service_is_ready() for c in clients.values()))

    while time.monotonic() < ready_by and not all_ready():
        rclpy.spin_once(node, timeout_sec=0.2)
        pids = graph.pids()
        if graph.process.poll() is not None:
            raise RuntimeError(f'the launch runner ended during start-up; see {opts.log}')
    if not all_ready():
        missing = [n for n, c in clients.items() if not c.service_is_ready()]
        missing += [] if action.server_is_ready() else ['arrange_objects action']
        raise RuntimeError(f'graph not ready after {opts.startup_timeout:g} s (nodes {sorted(pids)}, '
                           f'services missing {missing}); see {opts.log}')
    return pids


def _collect_answers(pending, stats, call_timeout) -> list:
    """Count the answers and time-outs of the ``pending`` calls (removing them); the successful
    ``generate_scene`` answers, whose rooms are arranged and edited next."""
    rooms = []
    for name, (call, sent, bad) in list(pending.items()):
        s = stats[name]
        answer = call.answer()
        if answer is not None:
            del pending[name]
            s.latencies_s.append(time.monotonic() - sent)
            if answer.success:
                s.ok += 1
                s.bad_accepted += bad
            else:
                s.error += 1
                s.bad_refused += bad
                s.messages[answer.message[:100]] += 1
            if name == 'generate_scene' and answer.success:
                rooms.append(answer)
        elif time.monotonic() - sent > call_timeout:
            del pending[name]
            call.abandon()
            s.timeout += 1
    return rooms


def run(opts) -> int:
    """Start the graph, drive it for opts.duration s, stop it, write and print the record."""
    import rclpy
    from rclpy.action import ActionClient
    from rclpy.qos import qos_profile_sensor_data
    from scene_interfaces.action import ArrangeObjects as ArrangeObjectsAction
    from scene_interfaces.msg import ActivityAnticipation, PlacingItem, SegmentArray, SkeletonFrame
    from scene_interfaces.srv import (AddObject, Anticipate, ArrangeObjects, GenerateScene, PlanPlacements,
                                      RemoveObject)
    from sensor_msgs.msg import CameraInfo
    from anticipation_node.anticipation_conversion import arrays_to_frame
    from anticipation_node.data_paths import default_data_dir
    from anticipation_node.utkinect import load_utkinect
    from placing_node.conversion import points_to_cloud

    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.pop('ROS_STATIC_PEERS', None)  # unicast discovery to them whatever the range
    # one generator per stream of draws, so that each service's requests follow from the seed
    rng = {name: np.random.default_rng([opts.seed, i]) for i, name in
           enumerate(('generate_scene', 'arrange_objects', 'anticipate', 'plan_placements'), start=2)}
    notes = []
    data_dir = default_data_dir()
    sequences = load_utkinect(data_dir) if (data_dir / 'utkinect').is_dir() else []
    if not sequences:
        notes.append(f'no UTKinect data under {data_dir}: skeleton stream and anticipate skipped')
        print(f'soak: {notes[-1]}', flush=True)
    print('soak: taking the simulated-Kinect clouds of the placing objects and areas', flush=True)
    clouds = _perceived_pairs(opts.seed)

    opts.log.parent.mkdir(parents=True, exist_ok=True)
    graph = Graph(opts.launch_file, [f'rate_hz:={opts.rate_hz}'], opts.log)
    rclpy.init()
    node = rclpy.create_node('soak_driver')
    stats = {name: CallStats() for name in SERVICE_NODE}
    samples = {name: [] for name in NODES}
    topics = Counter()
    ended = {}
    try:
        node.create_subscription(CameraInfo, '/camera/camera_info',
                                 lambda _m: topics.update(['camera/camera_info']), qos_profile_sensor_data)
        node.create_subscription(SegmentArray, '/segments', lambda _m: topics.update(['segments']), 10)
        node.create_subscription(ActivityAnticipation, '/anticipations',
                                 lambda _m: topics.update(['anticipations']), 10)
        skeletons = node.create_publisher(SkeletonFrame, '/skeleton_frames', qos_profile_sensor_data)
        clients = {'generate_scene': node.create_client(GenerateScene, '/generate_scene'),
                   'remove_object': node.create_client(RemoveObject, '/remove_object'),
                   'add_object': node.create_client(AddObject, '/add_object'),
                   'arrange_objects': node.create_client(ArrangeObjects, '/arrange_objects'),
                   'anticipate': node.create_client(Anticipate, '/anticipate'),
                   'plan_placements': node.create_client(PlanPlacements, '/plan_placements')}
        arrange_action = ActionClient(node, ArrangeObjectsAction, '/arrange_objects')
        if not sequences:
            del clients['anticipate']

        pids = _wait_until_ready(node, graph, clients, arrange_action, opts)
        print(f'soak: graph up, pids {pids}; driving it for {opts.duration:g} s', flush=True)

        stream = SkeletonStream(sequences) if sequences else None
        pending = {}        # service -> (ServiceCall or ActionCall, sent at, bad?)
        next_at = {'anticipate': 0.0, 'plan_placements': 1.0, 'generate_scene': 2.0,
                   'edit': 0.0 if opts.edit_every > 0 else math.inf}
        counters = Counter()
        arrange_room = []   # the generated room waiting for arrange_objects: (scene id, scene json)
        edit = {}           # the object of the current room that is removed and added again
        start = time.monotonic()
        next_sample = start

        def send(name, request, bad=False):
            call = (ActionCall(arrange_action, request, topics, name) if name.endswith(' action')
                    else ServiceCall(clients[name], request))
            pending[name] = (call, time.monotonic(), bad)
            stats[name].sent += 1
            stats[name].bad_sent += bad

        def placing_request():
            i = counters['plan_placements']
            counters['plan_placements'] += 1
            bad = i % 5 == 1   # early, so that a short run has one too
            obj, area = PLACING_PAIRS[counters['good placing'] % len(PLACING_PAIRS)]
            counters['good placing'] += not bad
            obj_pts = _subsample(clouds[obj], rng['plan_placements'])
            area_pts = _subsample(clouds[area], rng['plan_placements'])
            if bad:   # alternately an empty object cloud and an all-NaN one
                obj_pts = np.zeros((0, 3)) if (i // 5) % 2 == 0 else np.full((50, 3), np.nan)
            req = PlanPlacements.Request(top_k=3, check_stability=True)
            req.header.frame_id = 'placing_area'
            req.objects = [PlacingItem(id=obj, item_class=obj, cloud=points_to_cloud(obj_pts))]
            req.areas = [PlacingItem(id=area, item_class=area, cloud=points_to_cloud(area_pts))]
            return req, bad

        while True:
            now = time.monotonic()
            if now >= next_sample:   # sample first: the last sample is taken at the end
                t_s = now - start
                for name, pid in pids.items():
                    try:
                        samples[name].append({'t_s': round(t_s, 2), **read_proc(pid)})
                    except ProcessLookupError:
                        notes.append(f'{name} (pid {pid}) gone at {t_s:.0f} s')
                        print(f'soak: {notes[-1]}', flush=True)
                        pids = {n: p for n, p in pids.items() if n != name}
                if now - start >= opts.duration:
                    break
                next_sample = min(next_sample + opts.interval, start + opts.duration)
                done = now - start
                print(f'soak: {done:5.0f} s  ' + '  '.join(
                    f"{n} {samples[n][-1]['rss_kib'] / MIB:.0f} MiB" for n in pids if samples[n]), flush=True)
            if stream is not None:
                wall = time.time()
                for stamp, joints, person in stream.due(wall):
                    skeletons.publish(arrays_to_frame(stamp, joints, person_id=person))
                    topics['skeleton_frames'] += 1
            for answer in _collect_answers(pending, stats, opts.call_timeout):
                arrange_room.append((answer.scene_id, answer.scene_json))   # a generated room
                edit = edit_target(answer.scene_json)
            # new requests, each service one at a time, every so many seconds
            t = time.monotonic() - start
            if stream is not None and 'anticipate' not in pending and t >= next_at['anticipate'] \
                    and len(stream.recent) >= 10:
                history = [arrays_to_frame(st, j, person_id=p) for st, j, p in stream.recent]
                send('anticipate', Anticipate.Request(history=history, horizon_s=3.0, top_k=3,
                                                      seed=int(rng['anticipate'].integers(1, 2**31))))
                next_at['anticipate'] = t + opts.anticipate_every
            if 'plan_placements' not in pending and t >= next_at['plan_placements']:
                request, bad = placing_request()
                send('plan_placements', request, bad)
                next_at['plan_placements'] = t + opts.place_every
            if not {'generate_scene', 'arrange_objects', 'arrange_objects action'} & set(pending):
                if arrange_room:   # the service and the action (with feedback) in turn
                    scene_id, scene_json = arrange_room.pop()
                    room_type = next(r for r in ROOM_TYPES if scene_id.startswith(r))
                    fields = dict(scene_json=scene_json, object_classes=list(ROOM_OBJECTS[room_type]),
                                  seed=int(rng['arrange_objects'].integers(1, 2**31)))
                    if counters['arrange'] % 2 == 0:
                        send('arrange_objects', ArrangeObjects.Request(**fields))
                    else:
                        send('arrange_objects action', ArrangeObjectsAction.Goal(**fields))
                    counters['arrange'] += 1
                elif t >= next_at['generate_scene']:
                    room_type = ROOM_TYPES[counters['generate_scene'] % len(ROOM_TYPES)]
                    counters['generate_scene'] += 1
                    send('generate_scene', GenerateScene.Request(
                        room_type=room_type, seed=int(rng['generate_scene'].integers(0, 10_000)), arrangement=0))
                    next_at['generate_scene'] = t + opts.arrange_every
            if edit and t >= next_at['edit'] and not {'generate_scene', 'remove_object',
                                                         'add_object'} & set(pending):
                if edit['removed']:
                    send('add_object', AddObject.Request(object_json=edit['json']))
                else:
                    send('remove_object', RemoveObject.Request(object_id=edit['id']))
                edit['removed'] = not edit['removed']
                next_at['edit'] = t + opts.edit_every
            rclpy.spin_once(node, timeout_sec=0.02)
        for name, (call, _sent, _bad) in pending.items():   # still running at the end: not counted
            call.abandon()
            stats[name].sent -= 1
            stats[name].bad_sent -= _bad
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        ended = graph.stop()

    return _report(opts, samples, stats, topics, ended, notes)


def _report(opts, samples, stats, topics, ended, notes) -> int:
    """Summarise a finished run, write its JSON record and print its tables; the exit code."""
    calls = {name: stats[name].as_dict() for name in SERVICE_NODE}
    summaries = {name: node_summary(samples[name],
                                    [calls[s] for s, n in SERVICE_NODE.items() if n == name])
                 for name in NODES if samples[name]}
    problems = [f'{n}: {how}' for n, how in ended.items() if not how.endswith('(stopped)')]
    problems += [f'{n} was not sampled to the end' for n in NODES
                 if not samples[n] or samples[n][-1]['t_s'] < opts.duration - 1.0]
    problems += [f'{s}: {c["bad_accepted"]} bad requests answered success=True' for s, c in calls.items()
                 if c['bad_accepted']]
    problems += [f'{s}: {c["timeout"]} calls unanswered within {opts.call_timeout:g} s'
                 for s, c in calls.items() if c['timeout']]
    record = {'duration_s': opts.duration, 'interval_s': opts.interval, 'seed': opts.seed,
              'rate_hz': opts.rate_hz, 'launch_file': str(opts.launch_file), 'log': str(opts.log),
              'periods_s': {'anticipate': opts.anticipate_every, 'plan_placements': opts.place_every,
                            'arrange': opts.arrange_every, 'edit': opts.edit_every},
              'samples': samples, 'calls': calls, 'topics': dict(topics), 'summary': summaries,
              'ended': ended, 'notes': notes, 'problems': problems}
    opts.out.parent.mkdir(parents=True, exist_ok=True)
    opts.out.write_text(json.dumps(record, indent=1, allow_nan=True) + '\n')
    print(markdown_table(summaries))
    print(f"\ntopics received/sent: {dict(topics)}")
    for s, c in calls.items():
        print(f"{s}: {c['sent']} sent, {c['ok']} ok, {c['error']} error ({c['bad_refused']} of "
              f"{c['bad_sent']} bad requests refused), {c['timeout']} unanswered")
    for line in notes + problems:
        print(f'soak: {line}')
    print(f'soak: record in {opts.out}, node output in {opts.log}')
    return 1 if problems else 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--duration', type=seconds, default=900.0, help='seconds of driving (default 900)')
    parser.add_argument('--interval', type=seconds, default=30.0,
                        help='seconds between samples of each node (default 30)')
    parser.add_argument('--seed', type=int, default=0, help='seed of rooms, clouds and request seeds')
    parser.add_argument('--out', type=Path, default=Path('out/soak.json'), help='JSON record')
    parser.add_argument('--log', type=Path, default=None,
                        help="the nodes' output (default: the --out path with .log)")
    parser.add_argument('--launch-file', type=Path,
                        default=WORKSPACE / 'launch' / 'scene_graph.launch.yaml')
    parser.add_argument('--rate-hz', type=positive, default=2.0,
                        help="sim_bridge camera rate, Hz (default 2.0, the launch file's)")
    parser.add_argument('--anticipate-every', type=seconds, default=4.0, help='s between anticipate calls')
    parser.add_argument('--place-every', type=seconds, default=6.0, help='s between plan_placements calls')
    parser.add_argument('--arrange-every', type=seconds, default=20.0,
                        help='s between generate_scene + arrange_objects')
    parser.add_argument('--edit-every', type=seconds_or_zero, default=2.0,
                        help='s between scene edits (remove_object, then add_object of the same object, '
                             'in the current room); 0: none')
    parser.add_argument('--call-timeout', type=seconds, default=120.0,
                        help='s after which a call counts as unanswered')
    parser.add_argument('--startup-timeout', type=seconds, default=120.0,
                        help='s to wait for every node and service')
    opts = parser.parse_args(argv)
    if not opts.launch_file.is_file():  # else the runner fails and the soak says only 'see the log'
        parser.error(f'--launch-file {opts.launch_file}: no such file (the project\'s launch file is '
                     f'{WORKSPACE / "launch" / "scene_graph.launch.yaml"})')
    if opts.log is None:
        opts.log = opts.out.with_suffix('.log')
    try:
        return run(opts)
    except (RuntimeError, FileNotFoundError) as exc:
        print(f'soak: {exc}', file=sys.stderr)
        return 2


if __name__ == '__main__':
    sys.exit(main())
