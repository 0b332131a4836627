"""Shadow replay: a recorded run of the rig replayed through a twin, and the residuals.

A bag in the twin's format (/r30a, /tunnel/state, /wing/state, the tunnel and surfaces commands,
/safety/status, /rig/description) is replayed through the sim node's own twin, run in-process
without ROS (a Rig inside its Interlock): driven with the bag's commands at the sim times they
were applied, in lock-step with the bag's time (exact at any speed-up: the twin does not run
against a clock), its outputs recorded as a bag, and its R30A roll rate and airspeed held against
the bag's: time histories, steady points, start/stop/reversal speeds. A run recorded by the twin
and shadowed with the same parameters and seed differs from its shadow by the sensor noise only.

Modules, in the order a replay uses them:

- ``params``      the twin a bag was recorded with (/rig/description, a params file on top)
- ``rollwing_ros.bag.columns``   a bag read once into columns (``bag.mcap_walk``: a finished
  file through its indexes; ``bag.flat_cdr``: a whole stream decoded at once)
- ``commands``    the :class:`Command` schedule: application times, ``plateau_commands``
- ``run``         the lock-step loop (``LockStep``) and ``run_twin``, a twin run without ROS
- ``twin_bag``    a twin run written as a bag in the twin's format (by a second process)
- ``residuals``   shadow - bag, the noise level, the departure criterion
- ``replay``      one shadow replay, start to finish (``shadow``)
- ``report``, ``figure``   shadow.json, shadow.md, shadow.png/.svg

The command is ``python -m rollwing_ros.shadow BAG``; ``run_twin`` and ``plateau_commands``
record synthetic twin runs for tests and benchmarks.
"""

from rollwing_ros.shadow_replay.commands import Command, plateau_commands
from rollwing_ros.shadow_replay.params import ShadowInputError, description_dict
from rollwing_ros.shadow_replay.run import LockStep, TwinRecord, run_twin

__all__ = [
    "Command",
    "LockStep",
    "ShadowInputError",
    "TwinRecord",
    "description_dict",
    "plateau_commands",
    "run_twin",
]
