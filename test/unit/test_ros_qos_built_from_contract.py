"""ros.qos builds the rclpy profiles from the contract's QoS data: every policy as written there
(the controller's command writer keeps 1000, the simulator's command reader 10: the two profiles
once both called COMMAND_QOS), every topic's type is an importable message class, and a
subscription adapts to what all publishers offer (as rosbag2)."""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from ddarm_idic.contract import topics as T
from ddarm_idic.ros import qos as Q


def test_profiles_follow_the_contract():
    writer, reader = Q.profile(T.COMMAND_WRITER_QOS), Q.profile(T.COMMAND_READER_QOS)
    assert (writer.depth, reader.depth) == (1000, 10)
    assert writer.durability == reader.durability == DurabilityPolicy.VOLATILE
    record = Q.profile(T.RECORD_QOS)
    assert record.durability == DurabilityPolicy.TRANSIENT_LOCAL and record.depth == 1000
    assert record.reliability == ReliabilityPolicy.RELIABLE
    keep_all = Q.profile(T.Qos("best_effort", "volatile", 5, "keep_all"))
    assert keep_all.history == HistoryPolicy.KEEP_ALL
    assert Q.profile(T.STATE_STREAM_QOS).depth == 100_000


def test_every_topic_type_is_a_message_class():
    names = [topic.name for topic in T.TOPICS]
    assert len(names) == len(set(names)) and set(T.BY_NAME) == set(names)
    for topic in T.TOPICS:
        cls = Q.message_class(topic.type)
        assert cls.__name__ == topic.type.split("/")[-1], topic


def test_adapted_subscription_flags():
    reliable = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
    best_effort = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
    assert Q.adapted_flags([reliable]) == (True, True)
    assert Q.adapted_flags([reliable, best_effort]) == (False, False)
    assert Q.adapted_flags([]) == (True, False)
