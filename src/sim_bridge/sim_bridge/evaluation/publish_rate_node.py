"""The rate at which a running sim_bridge node publishes, over DDS (needs ROS 2).

Usage (workspace sourced; starts its own sim_bridge process on loopback)::

    python -m sim_bridge.evaluation.publish_rate_node [--rate 5] [--duration 30]
        [--room-type office --room-seed 0] [--cloud] [--seed 0]

It starts ``python -m sim_bridge.node`` with ``rate_hz = --rate``, waits for the first frame,
then counts the ``camera/camera_info`` messages (sent once per frame, after the cloud and
the images) for ``--duration`` seconds and prints the achieved rate over the requested
one. With ``--cloud`` it also subscribes to the 640 x 480 cloud, as a consumer would, and
counts those too. It also reads the node's CPU time (Linux /proc) to tell the pipeline's cost
from the share of the CPU it got on a busy machine.
"""
from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import time


def _cpu_seconds(pid):
    """User + system CPU time of a process, seconds (Linux /proc), or None."""
    try:
        fields = open(f'/proc/{pid}/stat').read().rsplit(')', 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')
    except (OSError, ValueError, IndexError):
        return None


def main(argv=None):
    parser = argparse.ArgumentParser(prog='python -m sim_bridge.evaluation.publish_rate_node',
                                     description=__doc__.split('\n\n')[0])
    parser.add_argument('--rate', type=float, default=5.0, help='requested rate_hz')
    parser.add_argument('--duration', type=float, default=30.0, help='seconds to count')
    parser.add_argument('--room-type', default='office', help="'' for the tabletop demo")
    parser.add_argument('--room-seed', type=int, default=0)
    parser.add_argument('--seed', type=int, default=0, help='depth-noise seed of the node')
    parser.add_argument('--cloud', action='store_true', help='also subscribe to the cloud')
    parser.add_argument('--quick', action='store_true', help='count for 8 s')
    args = parser.parse_args(argv)
    if args.rate <= 0 or args.duration <= 0:
        parser.error('rate, duration: expected positive values')
    import rclpy
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import CameraInfo, PointCloud2

    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    env.setdefault('ROS_DOMAIN_ID', '45')
    os.environ.update(ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID=env['ROS_DOMAIN_ID'])
    command = [sys.executable, '-m', 'sim_bridge.node', '--ros-args', '-p', f'rate_hz:={args.rate}',
               '-p', f'room_seed:={args.room_seed}', '-p', f'seed:={args.seed}']
    if args.room_type:
        command += ['-p', f'room_type:={args.room_type}']
    node_proc = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL,
                                 stderr=subprocess.DEVNULL, start_new_session=True)
    rclpy.init()
    probe = rclpy.create_node('sim_bridge_rate_probe')
    info, clouds = [], []
    probe.create_subscription(CameraInfo, '/camera/camera_info',
                              lambda m: info.append(time.monotonic()), qos_profile_sensor_data)
    if args.cloud:
        probe.create_subscription(PointCloud2, '/camera/depth/points',
                                  lambda m: clouds.append(time.monotonic()), qos_profile_sensor_data)
    try:
        deadline = time.monotonic() + 120.0
        while not info and time.monotonic() < deadline:
            rclpy.spin_once(probe, timeout_sec=0.1)
        if not info:
            print('no frame from sim_bridge within 120 s')
            return 1
        start = time.monotonic()
        cpu_start = _cpu_seconds(node_proc.pid)
        duration = 8.0 if args.quick else args.duration
        while time.monotonic() < start + duration:
            rclpy.spin_once(probe, timeout_sec=0.05)
        end = time.monotonic()
        cpu_end = _cpu_seconds(node_proc.pid)
    finally:
        probe.destroy_node()
        rclpy.try_shutdown()
        node_proc.send_signal(signal.SIGINT)
        try:
            node_proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            node_proc.kill()
            node_proc.wait()
    n_info = sum(1 for t in info if start <= t <= end)
    rate = n_info / (end - start)
    load = os.getloadavg()[0]
    print(f'sim_bridge ({args.room_type or "tabletop demo"}): {n_info} frames in {end - start:.1f} s '
          f'= {rate:.2f} Hz, requested {args.rate:.2f} Hz, ratio {rate / args.rate:.2f}; '
          f'load average {load:.1f} on {os.cpu_count()} cores')
    if cpu_start is not None and cpu_end is not None and n_info:
        per_frame = (cpu_end - cpu_start) / n_info
        print(f'  the node used {cpu_end - cpu_start:.1f} s of CPU, {per_frame * 1000:.0f} ms per frame: '
              f'{1.0 / per_frame:.2f} Hz if it had a core to itself (ratio '
              f'{1.0 / per_frame / args.rate:.2f})')
    if args.cloud:
        n_cloud = sum(1 for t in clouds if start <= t <= end)
        print(f'  clouds received by a Python subscriber: {n_cloud / (end - start):.2f} Hz')
    return 0


if __name__ == '__main__':
    sys.exit(main())
