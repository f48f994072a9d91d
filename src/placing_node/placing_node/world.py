"""A PyBullet world that owns its client (DIRECT mode) and builds compound bodies.

Every PyBullet call passes ``physicsClientId``; several worlds can live in one
process.  Compound collision shapes are loaded from a temporary Wavefront OBJ
with one object per convex part (PyBullet turns each into a convex hull).
"""

import os
import tempfile
from collections import namedtuple

import numpy as np
import pybullet as pb

from placing_node.geometry import obj_text

Pose = namedtuple('Pose', ['position', 'quaternion'])


class PhysicsWorld:
    """A headless rigid-body world.

    Parameters
    ----------
    time_step : float, seconds
    gravity : float, m/s^2, along -z
    lateral_friction : float
        Coulomb friction coefficient for every body.
    """

    def __init__(self, time_step=1.0 / 240.0, gravity=9.81, lateral_friction=0.6):
        if time_step <= 0:
            raise ValueError(f'time_step: expected > 0 seconds, got {time_step}')
        self.time_step = time_step
        self.lateral_friction = lateral_friction
        self._client = pb.connect(pb.DIRECT)
        self._tmp = tempfile.TemporaryDirectory(prefix='placing_world_')
        self._shapes = {}
        pb.setGravity(0.0, 0.0, -gravity, physicsClientId=self._client)
        pb.setTimeStep(time_step, physicsClientId=self._client)

    @property
    def client(self):
        """The PyBullet physics client id owned by this world."""
        return self._client

    def close(self):
        if self._client is not None:
            pb.disconnect(physicsClientId=self._client)
            self._client = None
            self._tmp.cleanup()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _shape(self, model):
        if model.name not in self._shapes:
            path = os.path.join(self._tmp.name, f'{model.name}.obj')
            with open(path, 'w') as f:
                f.write(obj_text(model.parts))
            shape = pb.createCollisionShape(pb.GEOM_MESH, fileName=path, physicsClientId=self._client)
            if shape < 0:
                raise RuntimeError(f'PyBullet could not build the collision shape of {model.name}')
            self._shapes[model.name] = shape
        return self._shapes[model.name]

    def add(self, model, position=(0.0, 0.0, 0.0), quaternion=(0.0, 0.0, 0.0, 1.0)):
        """Add a body for ``model`` (static if its mass is 0); return its body id.

        The model frame is the body frame; dynamic models are built in their
        centre-of-mass frame (see :mod:`placing_node.catalog`).
        """
        body = pb.createMultiBody(baseMass=model.mass, baseCollisionShapeIndex=self._shape(model),
                                  basePosition=position, baseOrientation=quaternion,
                                  physicsClientId=self._client)
        pb.changeDynamics(body, -1, lateralFriction=self.lateral_friction, restitution=0.0,
                          rollingFriction=1e-4, spinningFriction=1e-4,
                          physicsClientId=self._client)
        return body

    def pose(self, body):
        pos, quat = pb.getBasePositionAndOrientation(body, physicsClientId=self._client)
        return Pose(np.array(pos), np.array(quat))

    def set_pose(self, body, position, quaternion):
        pb.resetBasePositionAndOrientation(body, position, quaternion, physicsClientId=self._client)
        pb.resetBaseVelocity(body, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), physicsClientId=self._client)

    def step(self, n=1):
        for _ in range(n):
            pb.stepSimulation(physicsClientId=self._client)

    def penetration(self, body_a, body_b, margin=0.0):
        """Deepest penetration (metres, >= 0) between two bodies; 0 if they are apart."""
        pts = pb.getClosestPoints(body_a, body_b, margin, physicsClientId=self._client)
        if not pts:
            return 0.0
        return max(0.0, -min(p[8] for p in pts))

    def ray_test(self, origins, targets, chunk=16384):
        """Cast rays; return ``(body_ids (n,) int, fractions (n,), hit_normals (n, 3))``."""
        ids, fracs, normals = [], [], []
        for s in range(0, len(origins), chunk):
            res = pb.rayTestBatch(origins[s:s + chunk].tolist(), targets[s:s + chunk].tolist(),
                                  physicsClientId=self._client)
            ids.extend(r[0] for r in res)
            fracs.extend(r[2] for r in res)
            normals.extend(r[4] for r in res)
        return np.array(ids, dtype=int), np.array(fracs), np.array(normals, dtype=float).reshape(-1, 3)


class PoseSaver:
    """Context manager restoring a body's pose and velocity on exit."""

    def __init__(self, world, body):
        self.world, self.body = world, body

    def __enter__(self):
        self.saved = self.world.pose(self.body)
        return self

    def __exit__(self, *exc):
        self.world.set_pose(self.body, self.saved.position, self.saved.quaternion)
