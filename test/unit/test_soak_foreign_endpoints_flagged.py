"""bench_soak: a minute whose topics have an endpoint the run does not own (another run in its
ROS domain: a test's recorder subscribing, a second /joint_states publisher) is flagged; the
run's own graph (driver, controller, the bench) is not."""

from bench.bench_soak import OWN_GRAPH, foreign


def own():
    return {name: list(counts) for name, counts in OWN_GRAPH.items()}


def test_the_runs_own_graph_is_not_foreign():
    assert not foreign(own())
    assert not foreign({name: [0, 0] for name in OWN_GRAPH})  # a node gone: not another run


def test_another_subscriber_or_publisher_is_foreign():
    for name in OWN_GRAPH:
        for which in (0, 1):
            counts = own()
            counts[name][which] += 1
            assert foreign(counts), (name, which)
