"""QoS of the controller's record of the run, shared by its publishers and its readers.

``/idic/command`` and the ``/idic/*`` diagnostics keep their last :data:`RECORD_DEPTH` ticks
(4 s at 250 Hz) for late readers: a TRANSIENT_LOCAL reader that discovery matched after the
first ticks (the recorder, bringup's figures) gets them replayed on match, and a reader that
lags still gets every tick; VOLATILE readers match as well and get only new messages
(docs/interfaces.md).  ``/effort_controller/commands`` is not part of it: a driver that joins
late must never get an old command (:data:`COMMAND_QOS`, VOLATILE).
"""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

RECORD_DEPTH = 1000
RECORD_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=RECORD_DEPTH,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)

#: ``/effort_controller/commands``: VOLATILE (a driver that joins late never gets an old command),
#: but the writer keeps as many ticks as the record for a reliable reader that lags: with depth 10
#: a recorder starved of CPU for 40 ms of ticks loses commands from its bag (a loaded test run with
#: the lockstep nodes all starting at once reported 20 lost; this was the only recorded writer that
#: kept 10).  A driver keeps what its own reader depth says (the newest, usually): nothing old is
#: applied because the writer kept more.
COMMAND_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=RECORD_DEPTH,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
