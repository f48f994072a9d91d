"""PyBullet world: procedural rooms, a simulated Kinect with ground truth, and simulated arms (stands in for the robot)."""
