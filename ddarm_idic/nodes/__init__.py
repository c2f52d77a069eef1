"""The ROS 2 nodes: simulator, idic_controller, trajectory, recorder, fake_arm_driver,
load_publisher.  Thin shells: messages in, calls down, messages out.  See docs/nodes.md."""
