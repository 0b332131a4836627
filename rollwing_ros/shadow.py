"""Shadow replay of a recorded run: ``python -m rollwing_ros.shadow BAG [--params-file F]
[--out DIR] [--seed N] [--quiet]``; the live shadow beside a running rig:
``python -m rollwing_ros.shadow --live --measured NS [--params-file F] [--stop-margin M]``
(rollwing_ros.shadow_live.cli; ``--live --help`` for its options).

The twin (the sim node's rig and interlock, in-process, no ROS) is driven with the bag's own
tunnel and surface commands at the sim times they were applied, in lock-step with the bag's time;
its R30A roll rate and airspeed are held against the bag's. The twin's configuration, parameters,
seed and stamp origin come from the bag's /rig/description (a bag without one: the default
configuration, the R30A rate from the sample spacing, and the parameters said to be assumed);
``--params-file`` (a ROS 2 params file for rollwing_sim, or /**) overrides them, ``--seed`` the
seed. Writes in DIR (default: BAG/shadow) shadow.json (no NaN), shadow.md, shadow.png and .svg,
and the shadow's own bag in DIR/twin; prints one headline line unless --quiet.

Exit codes: 0 the shadow follows the bag; 1 it departs (a steady point of the bag unpaired,
stuck in one and rolling in the other, or its roll-rate residual beyond 3 noise levels: see
rollwing_ros.shadow_replay.residuals); 2 bad input (not a bag, no /r30a or /tunnel/state, no
commands, a bad params file or description) or an output that cannot be written, said on
stderr. The work is done by
rollwing_ros.shadow_replay.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rollwing_ros.shadow_replay.params import ShadowInputError
from rollwing_ros.shadow_replay.replay import shadow
from rollwing_ros.shadow_replay.report import headline


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        raise ShadowInputError(f"{self.prog}: {message}")


def main(argv: list[str] | None = None) -> int:
    """Run one shadow replay; the exit code (0 follows, 1 departs, 2 bad input). With
    ``--live``: the live shadow node (rollwing_ros.shadow_live.cli)."""
    args_in = sys.argv[1:] if argv is None else argv
    if "--live" in args_in:
        from rollwing_ros.shadow_live.cli import live_main

        return live_main(list(args_in))
    ap = _Parser(
        prog="python -m rollwing_ros.shadow",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("bag", help="the bag directory (or one .mcap file)")
    ap.add_argument("--params-file", type=Path, default=None, help="ROS 2 params file on top")
    ap.add_argument("--out", type=Path, default=None, help="output directory (BAG/shadow)")
    ap.add_argument("--seed", type=int, default=None, help="noise seed (the description's)")
    ap.add_argument("--no-bag", action="store_true", help="leave out the shadow's own bag")
    ap.add_argument("--quiet", action="store_true", help="no headline line")
    try:
        args = ap.parse_args(args_in)
        sh = shadow(args.bag, args.params_file, args.out, args.seed, not args.no_bag)
    except ShadowInputError as err:
        print(f"shadow: {err}", file=sys.stderr)
        return 2
    except OSError as err:
        print(f"shadow: {err}", file=sys.stderr)
        return 2
    if not args.quiet:
        print(headline(sh.result))
        p = sh.paths
        bag = f", {p['bag']}/" if "bag" in p else ""
        print(f"wrote {p['json']}, {p['md']}, {p['png']} (.svg){bag}")
    for why in sh.result["verdict"]["reasons"]:
        print(f"shadow: {why}", file=sys.stderr)
    return 1 if sh.departs else 0


if __name__ == "__main__":
    sys.exit(main())
