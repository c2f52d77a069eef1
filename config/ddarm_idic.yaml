# Parameters of the ddarm_idic nodes: the paper scenario (section 5) in lockstep sim time.
# Every value here is also the node's declared default; see README "Nodes and interfaces".
simulator:
  ros__parameters:
    use_sim_time: false            # the simulator is the clock source (/clock)
    arm: ""                        # a named arm (ddarm2 | panda) instead of urdf_path; empty: urdf_path
    urdf_path: ""                  # empty: the package's config/ddarm2.urdf
    locked_joints: []              # URDF joints held fixed (a gripper's); with arm: that arm's
    ee_frame: ee_link
    task: axes                     # axes (task_axes, the planar x, y) | position | pose
    task_axes: ["x", "y"]        # quoted: YAML 1.1 reads a bare y as a bool
    gravity: [0.0, 0.0, -9.81]
    joints: [joint1, joint2, joint3]   # order of /effort_controller/commands data
    integration_rate: 25000.0      # Hz, 40 us steps
    control_rate: 250.0            # Hz, lockstep tick and /clock rate
    integrator: semi_implicit_euler
    mode: lockstep                 # lockstep | realtime
    stamp_clock: sim               # realtime: sim (sim time, /clock) | system (a hardware loop on the system clock)
    lockstep_timeout: 1.0          # s of wall time without a command before on_lockstep_timeout
    on_lockstep_timeout: wait      # wait (sim time frozen, tick re-published) | zero_torque
    duration: 0.0                  # s of sim time after which the node exits; 0 runs forever
    initial_ee_position: [0.2, 0.0]
    initial_ee_orientation: []     # unit quaternion x, y, z, w (tasks with orientation rows)
    initial_objective: manipulability  # q0: this objective's null-space optimum at the start
    initial_seed: []               # empty: the named arm's seed or the planar arm's elbow posture
    initial_joint_positions: []    # empty: manipulability optimum at initial_ee_position
    wall_enabled: true
    wall_position: 0.65            # the paper's wall x = 0.65 m (when wall_normal is empty)
    wall_point: []                 # a contact plane instead: a point of it (m, base frame) ...
    wall_normal: []                # ... and its normal into the obstacle
    wall_stiffness: 200000.0
    wrench_frame: ee_link          # frame the /ft_sensor/wrench is expressed in
    payload_mass: 0.0              # kg, a tool the simulated arm carries (the F/T wrench sees it)
    payload_com: [0.0, 0.0, 0.0]   # m, its centre of mass in the end-effector frame
    payload_inertia: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # kg m^2 about it: ixx iyy izz ixy ixz iyz
    driver_rate_copies: true       # tick state and wrench again on /simulator/driver_rate/* (the controller's inputs under bringup)
    wait_for_peers: false          # realtime: start the clock once the controller and the trajectory node are matched (bringup sets it)
    wait_for_subscribers: []       # topics that need a matched reader before the first step (bringup --record-over-dds: the 25 kHz ones the recorder records)
    record: ""                     # in-process recording into this bag (bringup --record); empty: none
    record_topics: []              # its topics; empty: the recorder's default topics
    record_storage: mcap           # mcap | sqlite3

idic_controller:
  ros__parameters:
    use_sim_time: true
    autostart: true                # configure + activate at start; false: ros2 lifecycle set
    model_source: urdf_path        # urdf_path | robot_description (the topic)
    arm: ""                        # a named arm (ddarm2 | panda) instead of urdf_path
    urdf_path: ""
    locked_joints: []
    ee_frame: ee_link
    task: axes                     # axes (task_axes) | position | pose
    task_axes: ["x", "y"]        # quoted: YAML 1.1 reads a bare y as a bool
    gravity: [0.0, 0.0, -9.81]
    joints: [joint1, joint2, joint3]
    base_frame: base_link
    mode: lockstep                 # lockstep (sim) | realtime (real arms) | timer (slow drivers)
    lock_memory: true              # realtime, timer: mlockall after configure (lockstep: ignored)
    wait_for_reference: false      # read-only, lockstep: no tick before /idic/reference (bringup: true)
    control_rate: 250.0            # Hz
    alpha: 0.8                     # eq. 30, 0 < alpha <= 1
    Bd: [60.0, 0.0, 0.0, 60.0]     # m x m, row-major, or m values = diagonal (eq. 30); SPD
    Kd: [900.0, 0.0, 0.0, 900.0]   # m x m, row-major, or m values = diagonal (eq. 30); SPD
    beta_N: 20.0                   # section 5
    kappa: 100.0                   # section 5; 0: null motion only damped
    gain_ramp_time: 0.5            # s of tick time a runtime gain change is ramped over; 0: a step
    impedance_frame: base          # read-only: base | end_effector (Bd, Kd rotated with the hand)
    objective: manipulability      # read-only: manipulability | joint_centre | joint_limits
    null_basis: euclidean          # read-only: euclidean (V^T V = I) | weighted (V^T W V = I)
    controller_law: idic           # read-only: idic | identity_weighting | projected_osc | no_null_control
    weighting: ""                  # deprecated (use controller_law): '' = the law's W | inertia | identity
    torque_limits: [200.0, 100.0, 40.0]  # N m, joints order, <= URDF effort limits
    use_force_feedback: true       # false: f = 0, no waiting for the wrench
    torque_rate_limit: 0.0         # N m/s per joint command change; 0: off
    latency_compensation: true     # realtime: predict the state to when the command acts
    command_delay: 0.0005          # s, realtime: command published -> applied by the driver
    max_driver_period: 0.003       # s, realtime/timer: longer driver period -> no command
    stale_periods: 10              # realtime/timer: missed driver periods -> safe command
    stale_timeout_min: 0.05        # s, floor of that timeout (on sim time with use_sim_time)
    safe_command: zero_torque      # zero_torque | hold (gravity compensation + joint damping)
    hold_damping: [10.0, 5.0, 1.0] # N m s/rad, joints order, for hold
    stop_ramp_time: 0.1            # s of the safe command after a deactivate, then none
    join_max_speed: 0.55           # m/s: joining a late, far or new reference
    join_max_acceleration: 3.0     # m/s^2
    join_position_tolerance: 0.001 # m: closer than this (and ...) a new target is taken as is
    join_velocity_tolerance: 0.01  # m/s
    ft_sign: on_environment        # on_environment (the simulator's) | on_sensor
    ft_bias: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # subtracted from every wrench; ~/zero_ft_sensor
    target_max_velocity: [0.25, 1.0]      # ~/target_pose, ~/target_twist: m/s, rad/s (norms)
    target_max_acceleration: [1.0, 4.0]   # m/s^2, rad/s^2
    target_max_jerk: [10.0, 40.0]         # m/s^3, rad/s^3
    twist_timeout: 0.1             # s without a ~/target_twist before the reference comes to rest
    ft_tool_compensation: false    # subtract the payload's weight as the sensor sees it (per q)
    payload_mass: 0.0              # kg, a tool on the end-effector (added to the last body)
    payload_com: [0.0, 0.0, 0.0]   # m, its centre of mass in the end-effector frame
    payload_inertia: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # kg m^2 about it: ixx iyy izz ixy ixz iyz
    singular_threshold: 0.0        # sigma_0 of J (m): damped inverse below it; 0: off
    null_speed_limit: 0.0          # rad/s, soft limit of |V x_Nd'|; 0: off
    null_ramp_time: 0.0            # s, kappa ramped in when the null motion starts; 0: off
    input_reliability: auto        # auto (lockstep: reliable, else best_effort) | reliable | best_effort
    # the envelope's reference limits (docs/safety.md): every reference is clamped into them
    workspace_min: [-1.0, -1.0, -0.5]  # m, base_frame x y z: the box's lower corner (task position rows)
    workspace_max: [1.0, 1.0, 1.5]     # m: its upper corner
    max_tilt: 3.141592653589793    # rad between tool axis and base direction (orientation tasks); pi: none
    tilt_axis: [0.0, 0.0, 1.0, 0.0, 0.0, -1.0]  # tool axis (ee frame), base direction: hand down
    max_wrench_reference: [100.0, 10.0]  # N (force norm), N m (torque norm) of the wrench reference
    max_cartesian_speed: 1.0       # m/s: the reference's end-effector speed, whatever the source
    limits_read_only: true         # read-only: the envelope limits refused at runtime (docs/safety.md)
    max_contact_force: 300.0       # N, |f| above it for contact_force_periods ticks: stop (latched); 0: off
    contact_force_periods: 5       # consecutive ticks
    max_measured_speed: 2.0        # m/s, |J_v q'| above it: stop (latched until ~/resume); 0: off

trajectory:
  ros__parameters:
    use_sim_time: true
    frame_id: base_link
    center: [0.45, 0.0]            # (x, y): the planar circle; (x, y, z): in the plane of normal
    normal: [0.0, 0.0, 1.0]        # 3-D circle: plane normal (turn counter-clockwise about it)
    zero_direction: [1.0, 0.0, 0.0]  # 3-D circle: direction of angle 0
    orientation: [0.0, 0.0, 0.0, 1.0]  # R_d (x, y, z, w), fixed unless end_orientation is given
    end_orientation: []            # slerp to this R_d over the path; empty: fixed
    radius: 0.25
    duration: 6.0
    start_angle: 3.141592653589793
    clockwise: false
    start_delay: 0.5               # s from (re)start to the path's start time
    sample_rate: 250.0             # Hz of the points in /idic/reference
    path: circle                   # circle | poses (path_poses); a nav_msgs/Path on ~/path replaces either
    path_poses: []                 # path: poses: x y z qx qy qz qw per pose, base frame
    path_max_velocity: [0.2, 0.8]  # path of poses: translation m/s, rotation rad/s
    path_max_acceleration: [1.0, 3.0]  # m/s^2, rad/s^2
    path_max_jerk: [10.0, 30.0]    # m/s^3, rad/s^3

recorder:
  ros__parameters:
    use_sim_time: true             # bag timestamps = receive time on the sim clock
    output: ""                     # bag folder to create; empty: ./rosbag2_YYYY_MM_DD-HH_MM_SS
    storage: mcap                  # mcap | sqlite3
    topics: [/joint_states, /ft_sensor/wrench, /effort_controller/commands, /idic/command,
             /idic/reference, /idic/task_error, /idic/null_velocity, /idic/null_velocity_reference,
             /idic/manipulability, /idic/contact_force, /idic/orientation_error, /clock]
    history: keep_last             # keep_last (publishers never wait) | keep_all (they block)
    queue_depth: 100000            # messages per topic the DDS reader buffers
    max_batch: 5000                # messages taken from one topic per drain round
    discovery_period: 0.5          # s between graph looks for topics without a subscription
    report_period: 0.0             # s between progress lines; 0: only the summary at the end
