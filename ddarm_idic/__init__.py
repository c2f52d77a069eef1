"""ddarm_idic: inertially decoupled impedance control (IDIC) of redundant arms for ROS 2 Jazzy.

Layers, each importing only those before it (docs/layout.md; test/unit/test_layers_import_down.py):
``core`` (math) <- ``runtime`` (the controller's rules) <- ``contract`` (topics and parameters as
data) <- ``ros`` (rclpy adapters) and ``bag`` (bag files) <- ``analysis`` <- ``nodes`` <- ``cli``.
"""

__version__ = "0.1.0"
