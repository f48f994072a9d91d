"""Kinect frames of the sim_bridge rooms, with per-pixel ground-truth parts.

Shared by the benchmark and the segmentation evaluation. A "part" is one
primitive of the simulated world (a PyBullet link: a table top, one leg, a
book, one wall piece), identified per pixel by body and link.
"""
from __future__ import annotations

from typing import Iterator, NamedTuple

import numpy as np


class LabelledFrame(NamedTuple):
    """One rendered view.

    Attributes
    ----------
    scene_id : str
    view : int
    points : (480, 640, 3) float32, metres, world frame (z up, floor z = 0)
    rgb : (480, 640, 3) uint8
    part : (480, 640) int64
        Ground-truth part per pixel (body * 1000 + link + 1); -1 where the
        sensor has no return.
    part_label : (480, 640) int
        Index into ``sim_bridge.scene_format.PART_LABELS`` (Cornell-style part
        classes such as ``tableTop``); meaningless where ``part`` is -1.
    eye : (3,) float64, metres
        Camera position.
    """

    scene_id: str
    view: int
    points: np.ndarray
    rgb: np.ndarray
    part: np.ndarray
    part_label: np.ndarray
    eye: np.ndarray

    @property
    def nan_fraction(self) -> float:
        return float(1.0 - np.isfinite(self.points[..., 0]).mean())


def room_frames(room_types, seeds, views_per_room=None, noise_seed=0, min_nan=0.0, max_nan=1.0,
                width=640, height=480) -> Iterator[LabelledFrame]:
    """Render the default views of generated rooms.

    Parameters
    ----------
    room_types : sequence of str
        From ``sim_bridge.scene_format.ROOM_TYPES``.
    seeds : sequence of int
        Layout seeds of ``sim_bridge.room_generator.generate_room``.
    views_per_room : int, optional
        At most this many views per room (in the generator's order).
    noise_seed : int
        Seed of the Kinect's depth noise.
    min_nan, max_nan : float
        Keep only views whose fraction of pixels without a return lies in
        this range.
    width, height : int
        Image size, pixels.

    Yields
    ------
    LabelledFrame
    """
    # sim_bridge is only needed here, by the evaluation programs.
    from sim_bridge.kinect import SimulatedKinect
    from sim_bridge.room_generator import generate_room
    from sim_bridge.views import default_views
    from sim_bridge.world import SceneWorld

    for room_type in room_types:
        for seed in seeds:
            scene = generate_room(room_type, int(seed))
            with SceneWorld(scene) as world:
                kinect = SimulatedKinect(world.client_id, width=width, height=height,
                                         random_state=noise_seed + int(seed))
                kept = 0
                for v, pose in enumerate(default_views(scene)):
                    if views_per_room is not None and kept >= views_per_room:
                        break
                    frame = kinect.capture(pose)
                    nan = 1.0 - float(frame.valid.mean())
                    if not min_nan <= nan <= max_nan:
                        continue
                    truth = world.ground_truth(frame)
                    part = np.where(frame.valid & (frame.body_uid >= 0),
                                    frame.body_uid.astype(np.int64) * 1000 + frame.link_index + 1,
                                    -1)
                    kept += 1
                    yield LabelledFrame(scene.scene_id, v, frame.points_world, frame.rgb, part,
                                        truth.labels.astype(np.int64), pose[:3, 3].copy())


def tabletop_frame(noise_seed=0):
    """The tabletop demo room from its default view, as sim_bridge starts with it.

    Parameters
    ----------
    noise_seed : int
        Seed of the Kinect's depth noise.

    Returns
    -------
    frame : LabelledFrame
        Its ``part`` is the instance of each pixel (each body of the demo room is one part).
    names : tuple of str
        Instance names by part id (``'mug_0'``, ``'tableTop_0'``, ...).
    """
    from sim_bridge.simulator import Simulator
    from sim_bridge.world import NO_INSTANCE

    sim = Simulator(noise=True, seed=noise_seed, textures=False)
    try:
        capture = sim.capture()
    finally:
        sim.close()
    frame, truth = capture.frame, capture.truth
    part = np.where(frame.valid & (truth.instances != NO_INSTANCE), truth.instances, -1)
    eye = sim.camera_pose[:3, 3].copy()
    return (LabelledFrame(capture.scene_id, 0, frame.points_world, frame.rgb,
                          part.astype(np.int64), truth.labels.astype(np.int64), eye),
            capture.instance_names)
