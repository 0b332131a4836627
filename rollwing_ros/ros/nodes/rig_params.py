"""The sim node's parameters: one per rig-configuration field, with description, range and unit.

The rig configuration (YAML, :mod:`rollwing_ros.aeroelastic.config` and
:mod:`rollwing_ros.rig.twin_config`) is the one source of truth; each parameter here maps onto one
field of it, defaults to the file's value and overrides it when set (``-p`` or a params file).
Parameters marked runtime may be changed while the node runs (validated in the callback).
The ``faults.*`` parameters (the schedule of rollwing_ros.rig.faults, each time 0: off) take an
integer too (``faults.spring_lock_at:=200``): they are declared with dynamic typing and
:func:`apply` checks their type and range.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

from rollwing_ros.aero.lattice import MAX_EFFECTIVENESS
from rollwing_ros.aeroelastic.config import ConfigError, RigConfig
from rollwing_ros.rig.commands import CommandRejected
from rollwing_ros.rig.faults import MAX_JUMP_ANGLE, MAX_NOISE_FACTOR, MAX_TIME, MIN_NOISE_FACTOR
from rollwing_ros.rig.twin_config import (
    LOAD_FACTOR_MAX,
    STRIBECK_SPEED_MAX,
    VISCOUS_MAX,
    TwinConfig,
)
from rollwing_ros.ros.plumbing.node_params import NodeParam

if TYPE_CHECKING:
    from rollwing_ros.rig.safety import Interlock

#: How a run-time change of a parameter reaches the running rig, through its interlock (which
#: validates it and raises CommandRejected with the reason).
Apply = Callable[["Interlock", Any], None]


@dataclass(frozen=True)
class ParamSpec:
    """One node parameter that maps onto a field of the rig configuration.

    ``apply`` is set for the parameters that may change while the node runs: it hands the new
    value to the running rig (which validates it). ``dynamic_typing``: a number of either type
    is accepted (an integer for a real), its range checked by :func:`apply`, not by ROS.
    """

    name: str
    description: str
    lo: float | None
    hi: float | None
    get: Callable[[RigConfig, TwinConfig], Any]
    put: Callable[[RigConfig, TwinConfig, Any], tuple[RigConfig, TwinConfig]]
    apply: Apply | None = None
    unit: str = ""
    dynamic_typing: bool = False

    @property
    def runtime(self) -> bool:
        return self.apply is not None

    def param(self, cfg: RigConfig, twin: TwinConfig) -> NodeParam:
        """The node parameter, defaulting to this configuration's value."""
        v = self.get(cfg, twin)
        default = float(v) if isinstance(v, float) else v
        return NodeParam(
            self.name,
            default,
            self.description,
            self.lo,
            self.hi,
            self.runtime,
            self.unit,
            self.dynamic_typing,
        )

    def checked(self, value: Any) -> Any:
        """``value`` as a real number in range for a parameter of dynamic typing (ConfigError
        naming the parameter, its range and unit otherwise); any other parameter's as given
        (ROS has checked its type and range)."""
        if not self.dynamic_typing:
            return value
        lo = -math.inf if self.lo is None else self.lo
        hi = math.inf if self.hi is None else self.hi
        number = isinstance(value, int | float) and not isinstance(value, bool)
        if not (number and lo <= value <= hi):
            unit = f" {self.unit}" if self.unit else ""
            raise ConfigError(
                f"{self.name} = {value!r}: must be a number within [{lo:g}, {hi:g}]{unit}"
            )
        return float(value)


def _cfg(field: str) -> tuple[Callable[..., Any], Callable[..., tuple[RigConfig, TwinConfig]]]:
    return (lambda c, t: getattr(c, field)), (lambda c, t, v: (replace(c, **{field: v}), t))


def _twin(field: str) -> tuple[Callable[..., Any], Callable[..., tuple[RigConfig, TwinConfig]]]:
    return (lambda c, t: getattr(t, field)), (lambda c, t, v: (c, replace(t, **{field: v})))


def _sub(
    owner: str, field: str
) -> tuple[Callable[..., Any], Callable[..., tuple[RigConfig, TwinConfig]]]:
    """A field of a nested dataclass of the twin (friction, tunnel, r30a) or of the lattice."""
    if owner == "lattice":
        return (lambda c, t: getattr(c.lattice, field)), (
            lambda c, t, v: (replace(c, lattice=replace(c.lattice, **{field: v})), t)
        )
    return (lambda c, t: getattr(getattr(t, owner), field)), (
        lambda c, t, v: (c, replace(t, **{owner: replace(getattr(t, owner), **{field: v})}))
    )


def _nullable(getter: Callable[..., Any]) -> Callable[..., Any]:
    """ROS parameters have no None: -1 stands for 'calibrate / derive'."""
    return lambda c, t: -1.0 if getter(c, t) is None else getter(c, t)


def _from_nullable(putter: Callable[..., Any]) -> Callable[..., Any]:
    return lambda c, t, v: putter(c, t, None if v < 0.0 else v)


def _tunnel(field: str) -> Apply:
    """A tunnel parameter at run time: the top speed may only be lowered (the interlock's hard
    limit); the lag and the rate limit change the tunnel's dynamics."""
    if field == "max_speed":
        return lambda lock, v: lock.set_max_speed(float(v))
    return lambda lock, v: lock.set_tunnel_dynamics(field, float(v))


def _not_derived(name: str, value: float) -> float:
    """-1 (derive or calibrate) is for start-up only: at run time a value must be given."""
    if value < 0.0:
        raise CommandRejected(
            f"{name} = {value}: -1 (derive/calibrate) applies at start-up only; give a value"
        )
    return value


def _safety(field: str) -> tuple[Callable[..., Any], Callable[..., tuple[RigConfig, TwinConfig]]]:
    """A field of the twin's safety settings (read-only at run time)."""
    return (lambda c, t: getattr(t.safety, field)), (
        lambda c, t, v: (c, replace(t, safety=replace(t.safety, **{field: v})))
    )


def _fault(field: str) -> tuple[Callable[..., Any], Callable[..., tuple[RigConfig, TwinConfig]]]:
    """A field of the twin's fault schedule (start-up only: rollwing_ros.rig.faults)."""
    return (lambda c, t: getattr(t.faults, field)), (
        lambda c, t, v: (c, replace(t, faults=replace(t.faults, **{field: v})))
    )


_NEVER = " (s of sim time since the rig's reset; 0: never)"


def _effectiveness(
    which: str,
) -> tuple[Callable[..., Any], Callable[..., tuple[RigConfig, TwinConfig]]]:
    """A control surface's effectiveness factor (1.0 without that surface: nothing to scale)."""

    def get(c: RigConfig, t: TwinConfig) -> float:
        surface = getattr(c, which)
        return 1.0 if surface is None else float(surface.effectiveness)

    def put(c: RigConfig, t: TwinConfig, v: float) -> tuple[RigConfig, TwinConfig]:
        surface = getattr(c, which)
        if surface is None:
            if v != 1.0:
                raise ConfigError(f"the rig has no {which} surface to give an effectiveness")
            return c, t
        return replace(c, **{which: replace(surface, effectiveness=float(v))}), t

    return get, put


_fb = _sub("friction", "breakaway_moment")
_fs = _sub("friction", "sliding_moment")
_ri = _twin("roll_inertia")

SPECS: tuple[ParamSpec, ...] = (
    ParamSpec(
        "elastic_axis",
        "x_e/c: elastic axis of the torsion spring, as a fraction of the chord",
        0.0,
        1.0,
        *_cfg("elastic_axis"),
    ),
    ParamSpec(
        "torsional_stiffness",
        "K_alpha (the paper's 0.032 kgf m/rad = 0.3138 N m/rad)",
        1e-6,
        1e6,
        *_cfg("torsional_stiffness"),
        unit="N m/rad",
    ),
    ParamSpec("air_density", "air density rho", 0.1, 2.0, *_cfg("air_density"), unit="kg/m^3"),
    ParamSpec(
        "spring_locked",
        "true: torsion spring locked (rigid case), false: flexible",
        None,
        None,
        *_cfg("spring_locked"),
        apply=lambda lock, v: lock.rig.set_spring_locked(bool(v)),
    ),
    ParamSpec(
        "eta_te",
        "initial trailing-edge rotation (trailing edge down positive)",
        -0.785,
        0.785,
        *_cfg("eta_te"),
        unit="rad",
    ),
    ParamSpec("gearing_ratio", "initial r = eta_le/eta_te", -10.0, 10.0, *_cfg("gearing_ratio")),
    ParamSpec(
        "effectiveness.trailing_edge",
        "factor on the aerodynamic effect of the trailing-edge rotation (1: thin-airfoil "
        "theory, the paper's model; < 1: hinge-gap and viscous losses)",
        0.01,
        MAX_EFFECTIVENESS,
        *_effectiveness("te"),
    ),
    ParamSpec(
        "effectiveness.leading_edge",
        "factor on the aerodynamic effect of the leading-edge rotation (as the trailing edge's)",
        0.01,
        MAX_EFFECTIVENESS,
        *_effectiveness("le"),
    ),
    ParamSpec(
        "lattice.km", "chordwise vortex elements on the wing", 1, 400, *_sub("lattice", "km")
    ),
    ParamSpec("lattice.kn", "spanwise strips", 1, 200, *_sub("lattice", "kn")),
    ParamSpec("lattice.n_wake", "wake elements per strip", 1, 2000, *_sub("lattice", "n_wake")),
    ParamSpec(
        "lattice.relaxation",
        "relaxation factor of the last wake element",
        0.0,
        0.9999,
        *_sub("lattice", "relaxation"),
    ),
    ParamSpec(
        "lattice.lift_slope_factor",
        "factor on the lift of incidence, twist and roll rate (1: the lattice's own, the "
        "paper's model; 1.346: the paper's printed 3-D C_L,alpha 1.97 over ours)",
        0.01,
        5.0,
        *_sub("lattice", "lift_slope_factor"),
    ),
    ParamSpec(
        "aero_model",
        "unsteady aerodynamics: full (Eq. 16) or rom (Eq. 17)",
        None,
        None,
        *_twin("aero_model"),
    ),
    ParamSpec(
        "rom_modes",
        "R_a: aerodynamic modes kept by the reduced-order model",
        1,
        2000,
        *_twin("rom_modes"),
    ),
    ParamSpec(
        "roll_inertia",
        "roll moment of inertia (-1: derived from geometry and materials)",
        -1.0,
        1.0,
        _nullable(_ri[0]),
        _from_nullable(_ri[1]),
        unit="kg m^2",
        apply=lambda lock, v: lock.rig.set_roll_inertia(_not_derived("roll_inertia", v)),
    ),
    ParamSpec(
        "friction.breakaway_moment",
        "breakaway (static) friction (-1: calibrated from friction.start_speed)",
        -1.0,
        1.0,
        _nullable(_fb[0]),
        _from_nullable(_fb[1]),
        unit="N m",
        apply=lambda lock, v: lock.rig.set_friction(
            _not_derived("friction.breakaway_moment", v), lock.rig.friction.sliding
        ),
    ),
    ParamSpec(
        "friction.sliding_moment",
        "sliding (kinetic) friction (-1: calibrated from friction.stop_speed)",
        -1.0,
        1.0,
        _nullable(_fs[0]),
        _from_nullable(_fs[1]),
        unit="N m",
        apply=lambda lock, v: lock.rig.set_friction(
            lock.rig.friction.breakaway, _not_derived("friction.sliding_moment", v)
        ),
    ),
    ParamSpec(
        "friction.load_factor",
        "kappa: both friction moments times 1 + kappa q, q = rho U^2/2 (Coulomb friction of a "
        "bearing loaded by the drag); 0: off, the moments do not depend on the airspeed",
        0.0,
        LOAD_FACTOR_MAX,
        *_sub("friction", "load_factor"),
        unit="1/Pa",
    ),
    ParamSpec(
        "friction.stribeck_speed",
        "p_S of the Stribeck curve: rolling at rate p the friction is M_s + (M_b - M_s) "
        "exp(-(p/p_S)^2) + c_v |p|; 0: off, sliding friction once rolling",
        0.0,
        STRIBECK_SPEED_MAX,
        *_sub("friction", "stribeck_speed"),
        unit="rad/s",
    ),
    ParamSpec(
        "friction.viscous",
        "c_v: viscous friction, c_v |p| added to the rolling friction; 0: off",
        0.0,
        VISCOUS_MAX,
        *_sub("friction", "viscous"),
        unit="N m s/rad",
    ),
    ParamSpec(
        "friction.start_speed",
        "U_d for the breakaway calibration at r = 0",
        0.1,
        100.0,
        *_sub("friction", "start_speed"),
        unit="m/s",
    ),
    ParamSpec(
        "friction.stop_speed",
        "stop speed for the sliding calibration at r = 0",
        0.1,
        100.0,
        *_sub("friction", "stop_speed"),
        unit="m/s",
    ),
    ParamSpec(
        "torsion_inertia",
        "torsional inertia of the wing (0: quasi-static torsion)",
        0.0,
        1.0,
        *_twin("torsion_inertia"),
        unit="kg m^2",
    ),
    ParamSpec(
        "torsion_damping",
        "torsional damping",
        0.0,
        10.0,
        *_twin("torsion_damping"),
        unit="N m s/rad",
    ),
    ParamSpec(
        "tunnel.time_constant",
        "tunnel airspeed lag",
        0.0,
        60.0,
        *_sub("tunnel", "time_constant"),
        unit="s",
        apply=_tunnel("time_constant"),
    ),
    ParamSpec(
        "tunnel.max_rate",
        "tunnel airspeed rate limit",
        1e-3,
        100.0,
        *_sub("tunnel", "max_rate"),
        unit="m/s^2",
        apply=_tunnel("max_rate"),
    ),
    ParamSpec(
        "tunnel.max_speed",
        "tunnel top speed: at most the rig configuration's (a hard limit), at start-up or at run "
        "time",
        0.1,
        200.0,
        *_sub("tunnel", "max_speed"),
        unit="m/s",
        apply=_tunnel("max_speed"),
    ),
    ParamSpec(
        "max_deflection",
        "control-surface deflection limit: at most the rig configuration's (a hard limit), at "
        "start-up or at run time",
        1e-3,
        0.785,
        *_twin("max_deflection"),
        unit="rad",
        apply=lambda lock, v: lock.set_max_deflection(v),
    ),
    ParamSpec(
        "r30a.sample_rate",
        "R30A channel sample rate",
        1.0,
        20000.0,
        *_sub("r30a", "sample_rate"),
        unit="Hz",
    ),
    ParamSpec(
        "r30a.excitation_voltage",
        "RVDT excitation",
        0.1,
        30.0,
        *_sub("r30a", "excitation_voltage"),
        unit="V rms",
    ),
    ParamSpec(
        "r30a.sensitivity",
        "RVDT sensitivity",
        1e-4,
        10.0,
        *_sub("r30a", "sensitivity"),
        unit="V/V per rad",
    ),
    ParamSpec(
        "r30a.gain",
        "conditioner gain before the ADC",
        0.01,
        1e4,
        *_sub("r30a", "gain"),
        unit="V/V",
    ),
    ParamSpec("r30a.adc_bits", "ADC resolution", 4, 32, *_sub("r30a", "adc_bits"), unit="bits"),
    ParamSpec(
        "r30a.adc_range",
        "ADC input range (bipolar, +-)",
        0.1,
        100.0,
        *_sub("r30a", "adc_range"),
        unit="V",
    ),
    ParamSpec(
        "r30a.noise_rms",
        "white noise at the ADC input",
        0.0,
        10.0,
        *_sub("r30a", "noise_rms"),
        unit="V rms",
    ),
    ParamSpec(
        "r30a.excitation_noise_rms",
        "noise on the excitation measurement",
        0.0,
        10.0,
        *_sub("r30a", "excitation_noise_rms"),
        unit="V rms",
    ),
    ParamSpec(
        "r30a.excitation_filter_time",
        "time constant of the conditioner's low-pass on its excitation reference (0: none)",
        0.0,
        10.0,
        *_sub("r30a", "excitation_filter_time"),
        unit="s",
    ),
    ParamSpec(
        "r30a.rate_bandwidth",
        "roll-rate tracker bandwidth",
        0.01,
        1000.0,
        *_sub("r30a", "rate_bandwidth"),
        unit="Hz",
    ),
    ParamSpec(
        "safety.command_timeout",
        "command lease, in sim time: no fresh command within it runs the tunnel down and the "
        "surfaces to neutral (0: watchdog off)",
        0.0,
        3600.0,
        *_safety("command_timeout"),
        unit="s",
    ),
    ParamSpec(
        "safety.wall_grace",
        "wall time a lapsed lease also needs (faster than real time)",
        0.0,
        60.0,
        *_safety("wall_grace"),
        unit="s",
    ),
    ParamSpec(
        "safety.estop_deceleration",
        "fan run-down rate limit on an emergency stop",
        1e-3,
        100.0,
        *_safety("estop_deceleration"),
        unit="m/s^2",
    ),
    ParamSpec(
        "safety.trip_roll_rate",
        "|roll rate| that trips the emergency stop",
        1e-3,
        1e4,
        *_safety("trip_roll_rate"),
        unit="rad/s",
    ),
    ParamSpec(
        "safety.trip_twist",
        "|twist| that trips the emergency stop",
        1e-4,
        1.5,
        *_safety("trip_twist"),
        unit="rad",
    ),
    ParamSpec(
        "faults.spring_lock_at",
        "scheduled fault: the torsion spring locks, uncommanded, at this time" + _NEVER,
        0.0,
        MAX_TIME,
        *_fault("spring_lock_at"),
        unit="s",
        dynamic_typing=True,
    ),
    ParamSpec(
        "faults.r30a_stuck_at",
        "scheduled fault: the R30A's ADC code and output voltage freeze at their last value "
        "at this time (the reported angle stops, the roll rate decays to 0)" + _NEVER,
        0.0,
        MAX_TIME,
        *_fault("r30a_stuck_at"),
        unit="s",
        dynamic_typing=True,
    ),
    ParamSpec(
        "faults.r30a_jump_at",
        "scheduled fault: from this time the R30A reads the angle plus faults.r30a_jump_angle "
        "(a slipped coupling)" + _NEVER,
        0.0,
        MAX_TIME,
        *_fault("r30a_jump_at"),
        unit="s",
        dynamic_typing=True,
    ),
    ParamSpec(
        "faults.r30a_jump_angle",
        "the offset the R30A's reading jumps by at faults.r30a_jump_at",
        -MAX_JUMP_ANGLE,
        MAX_JUMP_ANGLE,
        *_fault("r30a_jump_angle"),
        unit="rad",
        dynamic_typing=True,
    ),
    ParamSpec(
        "faults.r30a_noise_at",
        "scheduled fault: from this time both noise levels of the R30A channel are "
        "faults.r30a_noise_factor times the configured ones" + _NEVER,
        0.0,
        MAX_TIME,
        *_fault("r30a_noise_at"),
        unit="s",
        dynamic_typing=True,
    ),
    ParamSpec(
        "faults.r30a_noise_factor",
        "the factor on the R30A's noise levels (r30a.noise_rms, r30a.excitation_noise_rms) "
        "from faults.r30a_noise_at",
        MIN_NOISE_FACTOR,
        MAX_NOISE_FACTOR,
        *_fault("r30a_noise_factor"),
        unit="V/V",
        dynamic_typing=True,
    ),
)

#: The node's own parameters (time and publishing), not part of the rig configuration.
NODE_PARAMS: tuple[NodeParam, ...] = (
    NodeParam(
        "config",
        "experimental_rig",
        "rig configuration: a YAML path or a name in rollwing_ros/config (the rig parameters "
        "default to its values)",
    ),
    NodeParam("own_clock", False, "true: the twin owns time and publishes /clock (sim time)"),
    NodeParam(
        "time_scale",
        1.0,
        "sim time per wall time; 0: as fast as possible",
        0.0,
        1e4,
        runtime=True,
    ),
    NodeParam(
        "state_rate",
        100.0,
        "publish rate of tunnel and wing state, in sim time (at most once per chunk of sim "
        "time: 4 Hz as fast as possible)",
        1.0,
        1000.0,
        unit="Hz",
    ),
    NodeParam(
        "diagnostics_rate",
        1.0,
        "publish rate of /diagnostics, in wall time",
        0.1,
        10.0,
        unit="Hz",
    ),
    NodeParam("seed", 0, "seed of the sensor noise", 0, 2**31 - 1),
    NodeParam(
        "reliable_sensors",
        False,
        "publish the sensor streams reliably (lossless recording) instead of best effort",
    ),
    NodeParam(
        "max_reliable_rate",
        0.0,
        "optional cap: with reliable_sensors, at most this many R30A messages per second of wall "
        "time when running as fast as possible; 0: no cap (credit-based flow control holds the "
        "twin to its slowest lossless reader, rollwing_ros.ros.plumbing.flow)",
        0.0,
        1e7,
        unit="messages/s",
    ),
    NodeParam(
        "r30a_stream",
        "auto",
        "how the R30A channel is published: samples (/r30a, a message per sample), blocks "
        "(/r30a/block, rollwing_msgs/R30ABlock, a message per chunk of sim time) or auto "
        "(samples at time_scale 1, blocks otherwise)",
    ),
    NodeParam(
        "flow_window",
        1.0,
        "credit-based flow control: the most sim time of R30A samples published ahead of the "
        "slowest reader that sends /flow/credit (at most 1000 messages)",
        0.01,
        10.0,
        unit="s",
    ),
    NodeParam(
        "flow_timeout",
        5.0,
        "wall time a reader's credit may stand still while the twin waits for it before it is "
        "no longer waited for (a stalled or killed reader)",
        0.1,
        3600.0,
        unit="s",
    ),
)

#: Every rig parameter by name.
BY_NAME: dict[str, ParamSpec] = {spec.name: spec for spec in SPECS}


#: The rig configuration's hard limits: a parameter may set them lower than the file, never
#: higher (the interlock's over-speed trip and deflection clamp stand on them, rollwing_ros.rig.safety).
HARD_LIMITS = ("tunnel.max_speed", "max_deflection")


def apply(cfg: RigConfig, twin: TwinConfig, values: dict[str, Any]) -> tuple[RigConfig, TwinConfig]:
    """The configuration with every given parameter value applied (validated by the dataclasses).

    ``cfg`` and ``twin`` are the rig configuration file's: a value above one of its
    :data:`HARD_LIMITS` is refused (ConfigError), as is a value of the wrong type.
    """
    for name in HARD_LIMITS:
        if name in values:
            ceiling = BY_NAME[name].get(cfg, twin)
            v = values[name]
            if isinstance(v, int | float) and not isinstance(v, bool) and v > ceiling:
                raise ConfigError(
                    f"{name} = {v:g} {BY_NAME[name].unit} is above the hard limit of {ceiling:g} "
                    f"{BY_NAME[name].unit} of the rig configuration '{cfg.name}' (a parameter "
                    "may only lower it; raise it in the configuration file)"
                )
    # the lattice's sizes at once: its memory bound is on their product, not on each step
    sizes = {k: values[f"lattice.{k}"] for k in ("km", "kn", "n_wake") if f"lattice.{k}" in values}
    if sizes:
        cfg = replace(cfg, lattice=replace(cfg.lattice, **sizes))
    for spec in SPECS:
        if spec.name in values and spec.name.removeprefix("lattice.") not in sizes:
            cfg, twin = spec.put(cfg, twin, spec.checked(values[spec.name]))
    return cfg, twin


def defaults(cfg: RigConfig, twin: TwinConfig) -> dict[str, Any]:
    """Each parameter's value in the configuration file."""
    return {p.name: p.default for p in rig_node_params(cfg, twin)}


def rig_node_params(cfg: RigConfig, twin: TwinConfig) -> tuple[NodeParam, ...]:
    """The rig parameters as the node declares them, defaulting to this configuration."""
    return tuple(spec.param(cfg, twin) for spec in SPECS)


def check_overrides(values: dict[str, Any], source: str) -> None:
    """Refuse, as the node does at start-up, a parameter that does not exist or a number outside
    its range (ConfigError naming ``source``, the parameter and the nearest valid name)."""
    import difflib

    known: dict[str, Any] = {p.name: p for p in NODE_PARAMS}
    known.update({s.name: s for s in SPECS})
    for name, v in values.items():
        spec = known.get(name)
        if spec is None:
            near = difflib.get_close_matches(name, list(known), n=1)
            hint = f"; did you mean '{near[0]}'?" if near else ""
            raise ConfigError(f"{source}: unknown parameter '{name}'{hint}")
        lo, hi = spec.lo, spec.hi
        if isinstance(v, bool) or not isinstance(v, int | float):
            continue
        if v != v or (lo is not None and v < lo) or (hi is not None and v > hi):
            raise ConfigError(f"{source}: {name} = {v} is outside its range {lo}..{hi}")
