"""Sending only once the recorder listens: so that a node's first messages are in the bag.

A volatile publisher's message reaches only the subscriptions matched when it is sent; a recorder
that discovers a topic a moment later misses it (a one-shot command, say). A node started with
``wait_for_recorder:=NAME`` holds its output until :func:`recorder_matched` says that the node
NAME subscribes to each of its topics and that every subscription the graph shows on them is
matched by its publisher; :func:`recorder_reads` says that NAME subscribes to each rig topic the
node acts on that has a publisher (so that the bag holds what the node saw when it acted).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any


def subscribes(node: Any, topic: str, name: str) -> bool:
    """Whether the node ``name`` has a subscription on ``topic`` (as ``node`` sees the graph)."""
    return any(s.node_name == name for s in node.get_subscriptions_info_by_topic(topic))


def recorder_matched(node: Any, publishers: Iterable[Any], recorder: str) -> bool:
    """True when ``recorder`` (a node name; empty: no wait) has a subscription on the topic of
    each publisher and each publisher matches every subscription on its topic."""
    if not recorder:
        return True
    for pub in publishers:
        subs = node.get_subscriptions_info_by_topic(pub.topic_name)
        if not any(s.node_name == recorder for s in subs):
            return False
        if pub.get_subscription_count() < len(subs):
            return False
    return True


def recorder_reads(node: Any, topics: Iterable[str], recorder: str) -> bool:
    """True when ``recorder`` (a node name; empty: no wait) subscribes to each of ``topics`` that
    has a publisher on the graph (a topic nobody publishes is not waited for)."""
    if not recorder:
        return True
    for topic in topics:
        if node.count_publishers(topic) > 0 and not subscribes(node, topic, recorder):
            return False
    return True


def recorded_count(msg: Any, topic: str, recorder: str = "rollwing_recorder") -> int | None:
    """From a /diagnostics message (DiagnosticArray): how many messages of ``topic`` the recorder
    has in closed chunks of its bag, or None if the message is not the recorder's or the topic is
    not (yet) recorded."""
    for st in msg.status:
        if st.name != recorder:
            continue
        for kv in st.values:
            if kv.key == f"received {topic}":
                return int(kv.value)
    return None
