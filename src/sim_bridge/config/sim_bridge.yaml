# Parameters of sim_bridge (see README, "The graph", and the docstring of sim_bridge/node.py).
/**:
  ros__parameters:
    rate_hz: 5.0                       # camera topics and ground truth, Hz
    frame_id: world                    # frame of clouds and poses (z up)
    camera_eye: [0.3, -0.3, 1.6]       # metres; settable at run time (moves the camera)
    camera_target: [2.0, 0.0, 0.74]    # metres; settable at run time
    noise: true                        # Kinect depth noise and quantisation
    seed: 0
    publish_images: true
    publish_ground_truth: true         # sim/ground_truth, latched
    textures: true                     # procedural textures (about 15 % of the render time)
    scene_file: ""                     # scene to load at start-up; empty: room_type
    room_type: ""                      # office | kitchen | living_room | bedroom; empty: tabletop demo
    room_seed: 0
    arrangement: 0
