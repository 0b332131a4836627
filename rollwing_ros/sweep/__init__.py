"""Tunnel ramps, without ROS: ramp profiles (profile), the sweep's state machine (sequencer) and the
speeds its steady points show (summary)."""
