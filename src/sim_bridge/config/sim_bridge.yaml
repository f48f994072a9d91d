# Parameters of sim_bridge (see README, "The graph").
/**:
  ros__parameters:
    rate_hz: 5.0                       # camera topics, Hz
    frame_id: world                    # frame of clouds and poses (z up)
    camera_eye: [0.3, -0.3, 1.6]       # metres
    camera_target: [2.0, 0.0, 0.74]    # metres
    noise: true                        # Kinect depth noise and quantisation
    seed: 0
    publish_images: true
