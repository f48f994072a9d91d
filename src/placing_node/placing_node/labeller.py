"""Labelling placements by rigid-body simulation (thesis Sec. 7.5.1, Fig. 7.4).

A placement is stable when the object, released at rest at the placement,
stays within ``max_translation`` metres and ``max_rotation_deg`` degrees of it
for ``duration`` seconds of simulated time.  The bounds (5 cm, 45 degrees)
let a spoon settle against the wall of a pen holder ("gravity caging",
Sec. 7.4.1: it tilts by about 35 degrees and its centre of mass moves by
about 4 cm), while an object that topples (60-90 degrees) or slides off fails.  To simulate many placements at
once, ``batch`` copies of the area are laid out ``spacing`` metres apart in one
world, each with its own copy of the object; every batch resets the object
copies and steps the whole world together.
"""

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from placing_node.clouds import check_poses
from placing_node.world import PhysicsWorld


@dataclass(frozen=True)
class LabelSettings:
    """Stability test settings and batching.

    Attributes
    ----------
    duration : float, seconds of simulated time a placement must stay
    max_translation : float, metres, largest movement of a stable placement
    max_rotation_deg : float, degrees, largest rotation of a stable placement
    check_every : int, simulation steps between two checks of the bounds
    max_penetration : float, metres, deepest start penetration simulated (deeper: colliding)
    batch : int, placements simulated together (copies of the area in one world)
    spacing : float, metres, distance between the copies
    time_step : float, seconds per simulation step
    """

    duration: float = 2.0
    max_translation: float = 0.05
    max_rotation_deg: float = 45.0
    check_every: int = 8
    max_penetration: float = 0.003
    batch: int = 32
    spacing: float = 4.0
    time_step: float = 1.0 / 240.0


class StabilityLabeller:
    """Simulate placements of one object in one area.

    Owns a PyBullet DIRECT world (:class:`placing_node.world.PhysicsWorld`) holding
    ``settings.batch`` copies of the area and of the object; close it with :meth:`close`
    or use the labeller as a context manager.

    Parameters
    ----------
    object_model, area_model : catalog.ShapeModel
        The object (mass > 0 kg) and the static area (mass 0).
    settings : LabelSettings
    """

    def __init__(self, object_model, area_model, settings=LabelSettings()):
        if object_model.mass <= 0:
            raise ValueError(f'object_model: expected a dynamic model (mass > 0 kg), got {object_model.mass}')
        self.settings = settings
        self.world = PhysicsWorld(time_step=settings.time_step)
        k = settings.batch
        side = int(np.ceil(np.sqrt(k)))
        self.offsets = np.array([(settings.spacing * (i % side), settings.spacing * (i // side), 0.0)
                                 for i in range(k)])
        self.areas = [self.world.add(area_model, position=o) for o in self.offsets]
        self.objects = [self.world.add(object_model, position=o + (0, 0, 50.0)) for o in self.offsets]

    def close(self):
        """Disconnect the labeller's PyBullet world."""
        self.world.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _park(self, j):
        self.world.set_pose(self.objects[j], self.offsets[j] + (0, 0, 50.0 + j), (0, 0, 0, 1))

    def colliding(self, rotations, translations):
        """Whether each start pose penetrates the area by more than ``max_penetration`` (no simulation).

        Parameters
        ----------
        rotations : (n, 3, 3) float
        translations : (n, 3) float, metres, in the area frame

        Returns
        -------
        (n,) bool

        Raises
        ------
        PlacingInputError
            Placements refused by :func:`placing_node.clouds.check_poses`.
        """
        rotations, translations = check_poses(rotations, translations)
        quats = Rotation.from_matrix(rotations).as_quat()
        out = np.zeros(len(quats), bool)
        for i, (q, t) in enumerate(zip(quats, translations)):
            self.world.set_pose(self.objects[0], t + self.offsets[0], q)
            out[i] = self.world.penetration(self.objects[0], self.areas[0]) > self.settings.max_penetration
        self._park(0)
        return out

    def label(self, rotations, translations):
        """Simulate each placement.

        Parameters
        ----------
        rotations : (n, 3, 3) float
        translations : (n, 3) float, metres, in the area frame

        Returns
        -------
        stable : (n,) bool
        colliding : (n,) bool, True where the start pose penetrates the area
            by more than ``max_penetration`` (such placements are not simulated)
        final_rotations : (n, 3, 3) float, orientation at the end of the
            simulation (for unstable placements: when they were found unstable)

        Raises
        ------
        PlacingInputError
            Placements refused by :func:`placing_node.clouds.check_poses`.
        """
        rotations, translations = check_poses(rotations, translations)
        s = self.settings
        n = len(rotations)
        quats = Rotation.from_matrix(rotations).as_quat()
        stable = np.zeros(n, bool)
        colliding = np.zeros(n, bool)
        final = rotations.copy()
        n_steps = int(round(s.duration / s.time_step))
        cos_lim = np.cos(np.deg2rad(s.max_rotation_deg))
        for start in range(0, n, s.batch):
            idx = np.arange(start, min(n, start + s.batch))
            live = []
            for j, i in enumerate(idx):
                self.world.set_pose(self.objects[j], translations[i] + self.offsets[j], quats[i])
            for j, i in enumerate(idx):
                if self.world.penetration(self.objects[j], self.areas[j]) > s.max_penetration:
                    colliding[i] = True
                    self._park(j)
                else:
                    live.append(j)
            for j in range(len(idx), s.batch):
                self._park(j)
            ok = np.ones(len(live), bool)
            p0 = np.array([translations[idx[j]] + self.offsets[j] for j in live]).reshape(-1, 3)
            q0 = Rotation.from_quat(quats[idx[live]]) if live else None
            for step in range(1, n_steps + 1):
                if not ok.any():
                    break
                self.world.step()
                if step % s.check_every and step != n_steps:
                    continue
                act = np.nonzero(ok)[0]
                poses = [self.world.pose(self.objects[live[a]]) for a in act]
                p = np.array([q.position for q in poses])
                q = Rotation.from_quat(np.array([q.quaternion for q in poses]))
                cos_half = np.abs((q * q0[act].inv()).as_quat()[:, 3])
                still = ((np.linalg.norm(p - p0[act], axis=1) <= s.max_translation)
                         & ((2 * cos_half ** 2 - 1) >= cos_lim))
                for a, rot in zip(act[~still], q[~still].as_matrix()):
                    # it moved: record where it was and take it out of the world's contacts
                    final[idx[live[a]]] = rot
                    self._park(live[a])
                ok[act[~still]] = False
            for a in np.nonzero(ok)[0]:
                final[idx[live[a]]] = Rotation.from_quat(self.world.pose(self.objects[live[a]]).quaternion).as_matrix()
            stable[idx[live]] = ok
        return stable, colliding, final
