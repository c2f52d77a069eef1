"""The nodes' rules, without ROS: what ``nodes/idic_controller.py`` (and the simulator) call.

Each module is one idea, a small class with plain numbers in and decisions out, and
its own unit tests (``test/unit/test_runtime_*.py``).  The node declares parameters,
converts messages to arrays, calls these and publishes; docs/nodes.md maps every
runtime rule to its class and its test.

=======================  ==================================================================
module                   decides
=======================  ==================================================================
``state_intake``         which JointStates can become torque (names, extra joints, lengths,
                         finiteness); header stamps without deserializing; the state period
``wrench_intake``        the force f of a tick (sign, bias, frame, fallback by stamp age)
``tick_rules``           which states are ticks (lockstep rule, realtime period crossing)
``scheduler``            per mode, when a tick happens: the lockstep wrench wait, the state held
                         for the reference, the re-sent command; realtime and timer ticks; the
                         watchdog's action (the safe command while stale); what is commanded
                         in each lifecycle state (activate, deactivate)
``stop_ramp``            which ticks of a deactivated controller still get the safe command
``controller_runtime``   the pieces built from the parameters; what every mode does alike (last
                         valid state, force, staged changes, restart, safe command, tick report)
``status``               the controller status (ready, state input, reference, wrench publishers)
                         behind the lifecycle state
``latency``              the measured state-to-command latency, the horizon, the predicted state
``reference_joiner``     the target: hold point, reference, or the join to it
``watchdog``             when the real-time input is stale (missed driver periods, a floor)
``safe_command``         zero_torque or hold (gravity compensation + joint damping)
``command_shaper``       joints order, rate limit, the safe command never delayed
``gain_staging``         which gains are valid; all changes applied at the next tick
``law_choice``           which control law runs (controller_law, the deprecated weighting)
``control_loop``         one tick: prediction, target, core torque, command
``statistics``           tick cost and latency for the exit line
``sim_setup``            the simulator's start pose and contact from its parameters
``pacing``               the simulator's loops on the wall clock: the lockstep wait for a
                         command, the real-time pacing and real-time factor
``sim_run``              what the simulator counts, and its summary line
=======================  ==================================================================
"""
