"""Run a ROS 2 YAML launch file: ``rollwing-launch FILE [name:=value ...]`` (the wheels have no
``ros2 launch``; rollwing_ros.ros.jobs.launcher).

FILE is a path, or the name of a launch file shipped in rollwing_ros/launch (``experiment``,
``two_twins``). ``name:=value`` sets the file's arguments; ``--show-args`` lists them and
``--print`` shows the command lines without starting anything. The nodes run on ``--domain N``,
else on ROS_DOMAIN_ID, else on domain 0 (printed at start). Ctrl-C stops every node.

Exit codes: 0 stopped by Ctrl-C or every node ended well; 2 a file, argument or domain that cannot
be run (one line, nothing started); otherwise the code of the node that ended the launch.
"""

from __future__ import annotations

import argparse
import sys

from rollwing_ros.ros.jobs.launcher import command_line, run_launch
from rollwing_ros.ros.plumbing.domains import choose_domain
from rollwing_ros.ros.plumbing.launch_file import (
    LaunchFileError,
    declared_arguments,
    launch_path,
    load_launch,
    parse_launch_arguments,
    shipped_launch_files,
)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="rollwing-launch",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument(
        "file", help=f"a launch file, or a shipped one ({', '.join(shipped_launch_files())})"
    )
    ap.add_argument("arguments", nargs="*", metavar="name:=value", help="launch arguments")
    ap.add_argument(
        "--domain", type=int, default=None, help="ROS domain id (default ROS_DOMAIN_ID)"
    )
    ap.add_argument("-s", "--show-args", action="store_true", help="list the file's arguments")
    ap.add_argument(
        "-p", "--print", action="store_true", help="print the nodes' command lines, start nothing"
    )
    args = ap.parse_intermixed_args(argv)
    try:
        given = parse_launch_arguments(args.arguments)
        path = launch_path(args.file)
        if args.show_args:
            print("Arguments (pass arguments as '<name>:=<value>'):")
            for a in declared_arguments(path):
                default = "(required)" if a.default is None else f"(default: '{a.default}')"
                print(f"\n    '{a.name}':\n        {a.description or 'no description'}")
                print(f"        {default}")
            return 0
        desc = load_launch(path, given)
        domain = choose_domain(args.domain, private=False)
    except (LaunchFileError, ValueError) as err:
        print(f"rollwing-launch: {err}", file=sys.stderr)
        return 2
    if args.print:
        print(f"# {domain.describe()}")
        for node in desc.nodes:
            print(command_line(node))
        return 0
    return run_launch(desc, domain)


if __name__ == "__main__":
    sys.exit(main())
