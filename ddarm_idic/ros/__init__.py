"""rclpy adapters shared by the nodes: parameters declared from the contract, time and stamps, QoS
profiles, pre-serialized messages, the rclpy internals the nodes rely on, executors, the Fast DDS
discovery profile.  See docs/layout.md."""
