"""Arrangements at once in one node: the latched humans are those of the later one; at a
stop, what waits for the sampler is refused."""
import json
import os
import threading

import pytest

rclpy = pytest.importorskip('rclpy', reason='ROS 2 is not sourced')
node_module = pytest.importorskip('ilcrf_node.node', reason='scene_interfaces is not built/sourced')

from scene_interfaces.srv import ArrangeObjects  # noqa: E402
from test_node_process import _scene  # noqa: E402


@pytest.fixture
def ilcrf():
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    rclpy.init(args=['--ros-args', '-p', 'gibbs_sweeps:=4'], domain_id=50 + os.getpid() % 50)
    node = node_module.IlcrfNode()
    yield node
    node.destroy_node()
    rclpy.shutdown()


def test_an_earlier_arrangement_converted_last_does_not_replace_the_latched_humans(
        ilcrf, monkeypatch):
    # the sampler is held for sampling only: the first arrangement's conversion (a fine
    # heatmap of a large room, here held on purpose) ended after the second had published
    published = []
    monkeypatch.setattr(ilcrf._poses, 'publish', lambda msg: published.append(list(msg.humans)))
    converting, second_done = threading.Event(), threading.Event()
    real = node_module.heatmaps_to_msgs
    calls = []

    def slow_first(*args):
        calls.append(1)
        if len(calls) == 1:
            converting.set()
            assert second_done.wait(30.0)
        return real(*args)
    monkeypatch.setattr(node_module, 'heatmaps_to_msgs', slow_first)
    scene = json.dumps(_scene())
    answers = {}

    def arrange(name, seed):
        answers[name] = ilcrf._run_arrangement(
            ArrangeObjects.Request(scene_json=scene, object_classes=['monitor'], seed=seed),
            ArrangeObjects.Response())
    first = threading.Thread(target=arrange, args=('first', 1))
    first.start()
    assert converting.wait(30.0)
    arrange('second', 2)
    second_done.set()
    first.join(30.0)
    assert answers['first'].success and answers['second'].success
    assert answers['first'].humans != answers['second'].humans   # the test tells them apart
    assert published == [answers['second'].humans]


def test_at_a_stop_what_waits_for_the_sampler_is_refused_and_the_running_one_finishes(ilcrf):
    # run_node calls on_stop_requested at SIGINT / SIGTERM: the goals and requests waiting
    # for the sampler were computed one after another, outlasting the launch runner's grace
    scene = json.dumps(_scene())
    answers = {}

    def arrange(name):
        answers[name] = ilcrf._run_arrangement(
            ArrangeObjects.Request(scene_json=scene, object_classes=['monitor'], seed=1),
            ArrangeObjects.Response())
    ilcrf._lock.acquire()   # the arrangement that samples now
    waiting = threading.Thread(target=arrange, args=('waiting',))
    waiting.start()
    ilcrf.on_stop_requested()
    waiting.join(5.0)
    assert not waiting.is_alive(), 'the waiting request was not answered at the stop'
    ilcrf._lock.release()
    assert not answers['waiting'].success
    assert 'stopping' in answers['waiting'].message, answers['waiting'].message
    arrange('after')   # the sampler is free, but nothing new starts during the stop
    assert not answers['after'].success and 'stopping' in answers['after'].message
