"""The Foxglove bridge: the live ROS 2 graph over the Foxglove WebSocket protocol, a control room
(the library behind ``python -m rollwing_ros.bridge``; the wheels have no foxglove_bridge).

What a client gets (serverInfo capabilities ``services``, ``parameters``, ``time``, and
``clientPublish`` only with ``--allow-control``), one module each:

- ``topics``: every ROS topic that has a publisher is advertised, as it is discovered (the graph
  is polled every 0.3 s), as one channel: message encoding ``cdr``, schema encoding ``ros2msg``,
  schema name the ROS type (``rollwing_msgs/msg/R30AChannel``, as rosbag2 and foxglove_bridge
  write it), schema data its full definition with every dependency. The messages are the raw CDR
  bytes, never deserialised. A topic is subscribed on ROS only while a client is subscribed to
  its channel. A subscription the SDK refuses because it came too soon after the advertisement
  (``Unknown channel ID``) is answered by advertising the channel again (see ``topics``).
- ``services``: every ROS service of the graph, callable from the Service Call panel (schemas
  named as foxglove_bridge names them, CDR payloads); a call times out with an error.
- ``parameters``: every node's parameters as ``/node_name.param_name``, read and set through the
  node's own parameter services (its checks apply; a refusal is a status message with the
  node's reason).
- ``client_publish``: with ``--allow-control`` only, tunnel and surface commands from the
  Publish panel, under a claim named for the viewer (``foxglove:<client id>``), numbered by the
  bridge, subject to the interlock like any controller; refusals are status messages.
- ``clock``: ``/clock`` (the twin's own clock) is the server's time and the messages' log time,
  so that plots follow sim time at any speed-up; without a ``/clock``, the wall clock.
- ``calls``: the handover from the server's threads to the ROS thread: rclpy touches the node
  from that one thread only; the server's threads wait for it with a timeout.

The bridge never slows the twin:

- QoS: best effort, volatile, keep-last ``queue`` for every topic, which matches reliable and
  best-effort publishers alike and asks them for nothing (a reliable reader would make a reliable
  publisher keep and repair samples for it). Latched topics (every publisher transient local:
  /safety/status, /sweep/result, /gearing/schedule) are the exception: reliable and transient
  local, or a viewer would never see the latched value; they carry a few messages in a run.
- One thread takes from the raw subscriptions with take_message (no executor) into a bounded
  queue per topic; a second thread sends from those queues to the WebSocket server. A full queue
  drops its oldest message and counts it; the server in turn keeps a bounded backlog per client
  (``message_backlog_size``, the oldest dropped), so a client that reads slowly, or not at all,
  only loses its own messages. A DDS reader that falls behind loses samples at the reader
  (keep-last), never at the writer; those are counted from sequence gaps.
- The command runs at niceness 10 (``--nice``): on a busy machine the twin gets the CPU first,
  and the bridge, falling behind, drops instead (counted).
- It has no rosout and no parameter services of its own. Drops and misses are logged as one
  summary line at most every 5 s and shown to the clients as a Foxglove status message.

A client subscribing to a latched topic that is already subscribed gets the last latched message
again (the server cannot send to one client alone: clients already subscribed see it twice).

The server speaks the subprotocol ``foxglove.sdk.v1`` only (foxglove-sdk offers no other): the
Foxglove app speaks it, and so does ``@foxglove/ws-protocol``'s client when the WebSocket is
opened with that name.

To run it beside a tunnel test: ``NodeProcess(bridge_spec(port))`` (its own process, stopped
with SIGINT, watching its supervisor like the other nodes), or :func:`serve` with a
``stop_event`` in a thread or child process of one's own.

Exit codes: 0 stopped by SIGINT, by ``stop_event`` or because its supervisor is gone; 128 + 15
stopped by SIGTERM; 2 a bad option, bad --ros-args, or a port it cannot serve on.
"""

from rollwing_ros.ros.nodes.bridge.server import (
    DEFAULT_HOST,
    DEFAULT_NICE,
    DEFAULT_PORT,
    DEFAULT_QUEUE,
    NAME,
    Bridge,
    bridge_spec,
    check_options,
    layout_path,
    serve,
)
from rollwing_ros.ros.nodes.bridge.topics import DropQueue, viewer_qos

__all__ = [
    "DEFAULT_HOST",
    "DEFAULT_NICE",
    "DEFAULT_PORT",
    "DEFAULT_QUEUE",
    "NAME",
    "Bridge",
    "DropQueue",
    "bridge_spec",
    "check_options",
    "layout_path",
    "serve",
    "viewer_qos",
]
