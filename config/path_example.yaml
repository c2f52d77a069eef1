# A path of poses for the trajectory node (docs/nodes.md#trajectory), on the Panda: a 10 cm
# square in the vertical plane x = 0.45 m from the Panda circle's start point, the hand
# pointing down, turned 45 degrees about z at the third corner.  Use it after config/panda.yaml:
#   trajectory --ros-args --params-file config/panda.yaml --params-file config/path_example.yaml
trajectory:
  ros__parameters:
    path: poses
    #            x     y     z     qx                  qy                  qz   qw
    path_poses: [0.45, 0.0,  0.6,  1.0,                0.0,                0.0, 0.0,
                 0.45, 0.1,  0.6,  1.0,                0.0,                0.0, 0.0,
                 0.45, 0.1,  0.5,  0.9238795325112867, 0.3826834323650898, 0.0, 0.0,
                 0.45, 0.0,  0.5,  1.0,                0.0,                0.0, 0.0,
                 0.45, 0.0,  0.6,  1.0,                0.0,                0.0, 0.0]
    path_max_velocity: [0.2, 0.8]      # m/s, rad/s
    path_max_acceleration: [1.0, 3.0]  # m/s^2, rad/s^2
    path_max_jerk: [10.0, 30.0]        # m/s^3, rad/s^3
