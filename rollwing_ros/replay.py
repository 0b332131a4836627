"""Publish a bag back with its original timing: ``python -m rollwing_ros.replay BAG [options]``.

Like ``ros2 bag play``: --rate (time scale), --loop, --topics (a selection), --clock [HZ]
(publish /clock from the bag's time), --wait-for-subscribers S. The QoS of each topic is restored
from the bag's offered_qos_profiles; messages go out as the recorded CDR bytes, timed by their
log_time (reception time), as rosbag2 does. A damaged, truncated or empty bag plays what is
intact and says on stderr what was skipped.

--expand-blocks: the R30A blocks a twin faster than real time publishes (/r30a/block) go out as
per-sample /r30a R30AChannel messages instead (with the block topic's QoS), each at its own
sample's time, in stamp order, as a consumer of /r30a would see them live; --topics /r30a then
takes the blocks too. Without it blocks replay as blocks.

--namespace NS: every recorded topic goes out under the ROS namespace NS (/r30a as /NS/r30a,
/tunnel/state as /NS/tunnel/state, the latched ones too with their QoS; the expanded samples as
/NS/r30a), so that a recorded run can play the rig's part beside a live twin on the same domain.
--topics takes the recorded names. The /clock of --clock stays /clock (as ros2 bag play's: a
node with use_sim_time reads /clock whatever its namespace). A bad namespace: exit 2, nothing
published; "/" is the recorded names. Services are not replayed (a bag holds topics only).

Exit codes: 0 everything played; 1 something was skipped (or nothing could be played); 2 no such
bag or a bad option. See rollwing_ros.ros.nodes.replayer.
"""

from __future__ import annotations

import argparse
import sys

from rollwing_ros.ros.nodes.replayer import play


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m rollwing_ros.replay",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("bag")
    ap.add_argument("--rate", type=float, default=1.0, help="time scale (2: twice as fast)")
    ap.add_argument("--loop", action="store_true")
    ap.add_argument("--topics", nargs="*", help="only these topics")
    ap.add_argument(
        "--duration",
        type=float,
        default=0.0,
        help="play only this many seconds of the bag (0: all)",
    )
    ap.add_argument(
        "--clock",
        type=float,
        nargs="?",
        const=100.0,
        default=0.0,
        help="publish /clock at this rate (Hz) from the bag's time",
    )
    ap.add_argument(
        "--wait-for-subscribers",
        type=float,
        default=0.0,
        help="before playing, wait up to this many seconds for a subscriber on each topic",
    )
    ap.add_argument(
        "--expand-blocks",
        action="store_true",
        help="publish /r30a/block blocks as per-sample /r30a messages, each at its sample's time",
    )
    ap.add_argument(
        "--namespace",
        default="",
        metavar="NS",
        help="publish every recorded topic under this ROS namespace (/r30a as /NS/r30a); "
        "the --clock /clock stays global",
    )
    args, ros_args = ap.parse_known_args(argv if argv is not None else sys.argv[1:])
    return play(
        args.bag,
        args.rate,
        args.loop,
        args.topics,
        args.duration,
        args.clock,
        args.wait_for_subscribers,
        ros_args,
        args.expand_blocks,
        args.namespace,
    )


if __name__ == "__main__":
    sys.exit(main())
