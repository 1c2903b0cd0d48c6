"""The graph a peer expects: the nodes and topic types of the node set under test, taken from
the topic tables in nodes/src/interface.rs (nodes/tests/ros_peer.rs passes them as
FLEXSTAGE_EXPECTED_NODES and FLEXSTAGE_EXPECTED_TOPICS), so the peers check the same table that
docs/nodes.md is generated from."""
import os
import time


def expected():
    nodes = [n for n in os.environ["FLEXSTAGE_EXPECTED_NODES"].split(",") if n]
    topics = dict(e.split("=", 1) for e in os.environ["FLEXSTAGE_EXPECTED_TOPICS"].split(";") if e)
    if not nodes or not topics:
        raise SystemExit("FAIL: no expected graph passed by the test")
    return nodes, topics


def check(node, ns, spin, fail):
    """Wait until every expected topic shows its type and every node is in `ns`; fail naming
    what is missing. Node names come from ros_discovery_info, which can lag the topics'
    discovery (more than 10 s once on a loaded 2-core machine): the waits end as soon as all
    are seen. Returns (number of nodes, number of topics)."""
    nodes, topics = expected()

    def missing_topics():
        types = dict(node.get_topic_names_and_types())
        return {t: types.get(t) for t, ty in topics.items() if ty not in types.get(t, [])}

    def missing_nodes():
        names = set(node.get_node_names_and_namespaces())
        return [n for n in nodes if (n, ns) not in names]

    for what, missing, seconds in [("topics", missing_topics, 10), ("nodes", missing_nodes, 30)]:
        end = time.time() + seconds
        while missing() and time.time() < end:
            spin(0.1)
        if missing():
            fail(f"documented {what} missing from the graph (name: types seen): {missing()}")
    return len(nodes), len(topics)
