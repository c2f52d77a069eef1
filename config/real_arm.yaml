# idic_controller on a real arm through ros2_control (docs/real_arm.md): joint_state_broadcaster
# on /joint_states, force_torque_sensor_broadcaster on /force_torque_sensor_broadcaster/wrench,
# a JointGroupEffortController named effort_controller (/effort_controller/commands),
# robot_state_publisher serving robot_description.  Start the controller with
#   idic_controller --ros-args --params-file config/real_arm.yaml \
#     -r /ft_sensor/wrench:=/force_torque_sensor_broadcaster/wrench
# (add -p autostart:=false and drive it with ros2 lifecycle set /idic_controller configure,
# activate, deactivate: docs/real_arm.md).
# The fake_arm_driver section is the package's stand-in for that hardware loop (a 1 kHz plant
# on the wall clock): try everything with it before the arm.
idic_controller:
  ros__parameters:
    use_sim_time: false            # the driver stamps states with the system clock
    model_source: robot_description  # the URDF robot_state_publisher serves (or urdf_path)
    urdf_path: ""
    ee_frame: ee_link
    task_axes: ["x", "y"]          # quoted: YAML 1.1 reads a bare y as a bool
    gravity: [0.0, 0.0, -9.81]
    joints: [joint1, joint2, joint3]   # order of the effort controller's joints
    base_frame: base_link
    mode: realtime                 # the real-arm mode: tick on the state crossing each period
    lock_memory: true              # pages locked in RAM (mlockall; needs ulimit -l: docs/real_arm.md)
    control_rate: 250.0
    alpha: 0.8
    Bd: [60.0, 0.0, 0.0, 60.0]
    Kd: [900.0, 0.0, 0.0, 900.0]
    beta_N: 20.0
    kappa: 100.0
    controller_law: idic           # read-only: idic | identity_weighting | projected_osc | no_null_control
    torque_limits: [200.0, 100.0, 40.0]
    use_force_feedback: true
    torque_rate_limit: 0.0
    latency_compensation: true     # predict the state to when its command acts
    command_delay: 0.0005          # s, publication -> applied by the driver (half a 1 kHz cycle)
    max_driver_period: 0.003       # s, a slower driver gets no command (docs/real_arm.md)
    stale_periods: 10              # missed driver periods before the safe command
    stale_timeout_min: 0.05        # s, floor of the stale timeout
    safe_command: hold             # gravity compensation + joint damping (a vertical arm stays up)
    hold_damping: [10.0, 5.0, 1.0] # N m s/rad, joints order
    stop_ramp_time: 0.1            # s of the safe command after a deactivate, then none
    join_max_speed: 0.55           # m/s, joining a late or far reference
    join_max_acceleration: 3.0     # m/s^2
    join_position_tolerance: 0.001 # m
    join_velocity_tolerance: 0.01  # m/s
    ft_sign: on_sensor             # an F/T sensor reports the force on itself
    ft_bias: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # set by ~/zero_ft_sensor
    input_reliability: best_effort # matches reliable and best-effort publishers
    limits_read_only: true         # read-only: the envelope limits refused at runtime (docs/safety.md)
    max_contact_force: 300.0       # N, |f| above it for contact_force_periods ticks: stop (latched); 0: off
    contact_force_periods: 5       # consecutive ticks
    max_measured_speed: 2.0        # m/s, |J_v q'| above it: stop (latched until ~/resume); 0: off

trajectory:
  ros__parameters:
    use_sim_time: false
    frame_id: base_link
    center: [0.45, 0.0]
    radius: 0.25
    duration: 6.0
    start_angle: 3.141592653589793
    clockwise: false
    start_delay: 3.0               # s: announced well ahead (call /trajectory/start when ready)
    sample_rate: 250.0

fake_arm_driver:
  ros__parameters:
    use_sim_time: false
    urdf_path: ""
    ee_frame: ee_link
    task_axes: ["x", "y"]
    gravity: [0.0, 0.0, -9.81]
    joints: [joint1, joint2, joint3]
    rate: 1000.0                   # Hz, the hardware loop
    lock_memory: true              # as controller_manager's
    integration_rate: 5000.0       # Hz of its physics
    initial_ee_position: [0.2, 0.0]
    initial_ee_orientation: []     # x, y, z, w of the hand for a pose task; empty: position task
    initial_joint_positions: []
    hold_until_first_command: true # held at the start pose until the controller commands
    extra_joints: [gripper_finger_joint]
    wall_enabled: true
    wall_position: 0.65
    wall_stiffness: 200000.0
    wrench_frame: ee_link
    ft_convention: on_sensor
    ft_bias: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    duration: 0.0
