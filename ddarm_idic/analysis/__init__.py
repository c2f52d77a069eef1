"""Analysis of runs, recorded (a bag) or computed (the core's scenario): metrics, figures, the
comparison of control laws.  ROS-free.  See docs/recording.md and docs/why_idic.md."""
