"""The simulated Kinect: intrinsics, range cut-off, noise growth and quantisation."""
import math

import numpy as np
import pybullet as pb
import pytest

from sim_bridge.kinect import (KINECT_BASELINE_M, KINECT_DISPARITY_STEP_PX, SimulatedKinect,
                               look_at)


@pytest.fixture()
def wall_client():
    """A client with one large wall whose distance from the origin is set by the test."""
    client = pb.connect(pb.DIRECT)
    half = [0.05, 6.0, 6.0]
    col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=client)
    vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=client)
    uid = pb.createMultiBody(0.0, col, vis, [2.0, 0.0, 0.0], physicsClientId=client)

    def place(distance):
        pb.resetBasePositionAndOrientation(uid, [distance + 0.05, 0.0, 0.0], [0, 0, 0, 1],
                                           physicsClientId=client)
    yield client, place
    pb.disconnect(physicsClientId=client)


FORWARD = look_at((0.0, 0.0, 0.0), (1.0, 0.0, 0.0))


def test_intrinsics_are_those_of_a_kinect():
    client = pb.connect(pb.DIRECT)
    try:
        cam = SimulatedKinect(client)
        assert (cam.width, cam.height) == (640, 480)
        assert cam.intrinsics.fx == pytest.approx(320 / math.tan(math.radians(28.5)))
        assert 42.0 < cam.vertical_fov_deg < 45.0
        k = cam.intrinsics.matrix()
        assert k.shape == (3, 3) and k[2, 2] == 1.0
    finally:
        pb.disconnect(physicsClientId=client)


@pytest.mark.parametrize('distance, valid', [(0.5, False), (1.5, True), (3.2, True), (4.2, False)])
def test_points_outside_the_range_are_nan(wall_client, distance, valid):
    client, place = wall_client
    place(distance)
    frame = SimulatedKinect(client, width=80, height=60, noise=False).capture(FORWARD)
    centre = frame.depth[25:35, 35:45]
    if valid:
        assert np.isfinite(centre).all()
        assert np.nanmedian(centre) == pytest.approx(distance, abs=0.01)
        assert np.isfinite(frame.points_camera[25:35, 35:45]).all()
    else:
        assert np.isnan(centre).all()
        assert np.isnan(frame.points_world[25:35, 35:45]).all()


def test_noise_standard_deviation_grows_with_distance(wall_client):
    client, place = wall_client
    stds = []
    for distance in (1.0, 2.0, 3.0):
        place(distance)
        exact = SimulatedKinect(client, width=160, height=120, noise=False).capture(FORWARD)
        noisy = SimulatedKinect(client, width=160, height=120, noise=True,
                                random_state=1).capture(FORWARD)
        stds.append(float(np.nanstd(noisy.depth - exact.depth)))
    assert stds[0] < stds[1] < stds[2]
    # sigma = 1.425e-3 z^2: about 1.4 mm at 1 m and 13 mm at 3 m, quantisation on top.
    assert stds[2] / stds[0] > 5.0
    assert 0.009 < stds[2] < 0.02


def test_depth_is_quantised_in_disparity(wall_client):
    client, place = wall_client
    place(3.0)
    cam = SimulatedKinect(client, width=160, height=120, noise=True, random_state=2)
    depth = cam.capture(FORWARD).depth
    values = np.unique(depth[np.isfinite(depth)])
    native_fx = 320.0 / math.tan(math.radians(28.5))
    disparity = native_fx * KINECT_BASELINE_M / values.astype(np.float64)
    steps = disparity / KINECT_DISPARITY_STEP_PX
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-3)
    assert len(values) < 60   # a few discrete levels, not a continuum


def test_same_seed_same_noise(wall_client):
    client, place = wall_client
    place(2.0)
    a = SimulatedKinect(client, width=80, height=60, random_state=7).capture(FORWARD).depth
    b = SimulatedKinect(client, width=80, height=60, random_state=7).capture(FORWARD).depth
    c = SimulatedKinect(client, width=80, height=60, random_state=8).capture(FORWARD).depth
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_world_points_follow_the_camera_pose(wall_client):
    client, place = wall_client
    place(2.0)
    frame = SimulatedKinect(client, width=80, height=60, noise=False).capture(FORWARD)
    x = frame.points_world[..., 0]
    assert np.nanmedian(x) == pytest.approx(2.0, abs=0.01)
    np.testing.assert_allclose(frame.points_camera[..., 2], frame.depth, equal_nan=True)


@pytest.mark.parametrize('kwargs, message', [
    (dict(width=0), 'width, height'),
    (dict(horizontal_fov_deg=190.0), 'horizontal_fov_deg'),
    (dict(min_range_m=3.0, max_range_m=1.0), 'range'),
])
def test_bad_camera_parameters(kwargs, message):
    with pytest.raises(ValueError, match=message):
        SimulatedKinect(0, **kwargs)


def test_look_at_rejects_degenerate_poses():
    with pytest.raises(ValueError, match='coincide'):
        look_at((1, 1, 1), (1, 1, 1))
    with pytest.raises(ValueError, match='parallel'):
        look_at((0, 0, 2), (0, 0, 0))
    with pytest.raises(ValueError, match=r'\(3,\)'):
        look_at((0, 0), (1, 1, 1))
    pose = look_at((0, 0, 1), (1, 0, 1))
    np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(pose[:3, 1], (0, 0, -1), atol=1e-12)   # image down is world down
