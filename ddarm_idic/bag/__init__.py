"""Bag files (rosbag2 MCAP and sqlite3, through rosbags): output paths, writing, reading a run.
ROS-free: no rclpy.  See docs/recording.md."""
