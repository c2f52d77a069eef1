"""ddarm_idic: inertially decoupled impedance control (IDIC) of redundant arms for ROS 2 Jazzy.

The numerical core (``ddarm_idic.core``) is ROS-free; the ROS 2 nodes live in
``ddarm_idic.nodes`` and recording/analysis tools in ``ddarm_idic.tools``.
"""

__version__ = "0.1.0"
