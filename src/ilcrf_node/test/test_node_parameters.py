"""Bad parameter values are refused at start-up as at run time, naming the parameter."""
import os

import pytest

rclpy = pytest.importorskip('rclpy', reason='ROS 2 is not sourced')
node_module = pytest.importorskip('ilcrf_node.node', reason='scene_interfaces is not built/sourced')


@pytest.fixture
def ros_args():
    started = []

    def init(*params):
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        rclpy.init(args=['--ros-args', *[a for p in params for a in ('-p', p)]],
                   domain_id=50 + os.getpid() % 50)
        started.append(True)
    yield init
    if started:
        rclpy.shutdown()


@pytest.mark.parametrize('param, match', [('heatmap_resolution:=0.0', 'heatmap_resolution'),
                                          ('gibbs_sweeps:=1', 'gibbs_sweeps'),
                                          ('alpha_h:=-1.0', 'alpha_h'),
                                          # each was accepted, then failed every request
                                          ('alpha_h:=.inf', 'alpha_h: expected a finite'),
                                          ('gibbs_sweeps:=1000000000', 'gibbs_sweeps'),
                                          ('seed:=-1', 'seed: expected >= 0'),
                                          ('heatmap_resolution:=0.000000001',
                                           'heatmap_resolution: expected finite'),
                                          # stamped on every marker and pose, which RViz drops
                                          ("frame_id:=''", 'frame_id: expected a tf2 frame'),
                                          ('frame_id:=/world', 'frame_id: expected a tf2 frame')])
def test_bad_start_up_value_is_refused_naming_it(ros_args, param, match):
    ros_args(param)
    with pytest.raises(ValueError, match=match):
        node_module.IlcrfNode()


def test_bad_run_time_value_is_refused_and_the_old_one_kept(ros_args):
    from rclpy.parameter import Parameter
    ros_args('heatmap_resolution:=0.2')
    node = node_module.IlcrfNode()
    try:
        result = node.set_parameters([Parameter('heatmap_resolution', value=0.0)])[0]
        assert not result.successful and 'heatmap_resolution' in result.reason
        assert node.get_parameter('heatmap_resolution').value == 0.2
        for frame in ('', '  ', '/world'):
            result = node.set_parameters([Parameter('frame_id', value=frame)])[0]
            assert not result.successful and result.reason.startswith('frame_id: expected')
        assert node.get_parameter('frame_id').value == 'world'
        assert node.set_parameters([Parameter('frame_id', value='map')])[0].successful
    finally:
        node.destroy_node()


def test_a_model_path_of_no_model_is_refused_naming_it(ros_args, tmp_path):
    # a text file was answered 'This file contains pickled (object) data. If you trust the
    # file you can load it unsafely ...'
    ros_args()
    node = node_module.IlcrfNode()
    try:
        text = tmp_path / 'notes.txt'
        text.write_text('not a model\n')
        with pytest.raises(ValueError,
                           match='model_path: .*notes.txt is not an ILCRF model') as err:
            node._load(str(text))
        assert 'pickle' not in str(err.value)
        assert node._load('') is node._model    # the shipped model still loads
    finally:
        node.destroy_node()


def test_a_request_sees_the_parameters_of_one_change_only(ros_args):
    # get_parameter one by one: a request read alpha_h from before and gibbs_sweeps from after
    # one set_parameters_atomically of both (all four mixtures seen within a second)
    import threading
    import time

    from rclpy.parameter import Parameter
    ros_args()
    node = node_module.IlcrfNode()
    states = [(1.0, 12), (2.0, 30)]
    stop = threading.Event()
    refused = []

    def change(i):
        alpha_h, sweeps = states[i % 2]
        result = node.set_parameters_atomically([Parameter('alpha_h', value=alpha_h),
                                                 Parameter('gibbs_sweeps', value=sweeps)])
        if not result.successful:
            refused.append(result.reason)

    def alternate():
        i = 0
        while not stop.is_set():
            change(i)
            i += 1
    # in one of the two states before the reading starts: the defaults (1.0, 40) were read
    # when the writer thread had not yet made its first change (seen under load)
    change(1)
    writer = threading.Thread(target=alternate)
    writer.start()
    seen = set()
    try:
        deadline = time.monotonic() + 2.0
        while time.monotonic() < deadline:
            params = node._params()
            seen.add((params.alpha_h, params.gibbs_sweeps))
    finally:
        stop.set()
        writer.join()
        node.destroy_node()
    assert not refused, refused
    assert seen <= set(states) and seen, seen
