"""The ROS plumbing every node and job shares: QoS, inboxes without an executor, batch and
fixed-layout CDR, credit-based flow control, the launcher and graph helper, a node's command line
and parameter table, discovery, supervision and the SROS2 check. Imports no node and no job."""
