"""The twin's additions to a rig configuration: the ``twin:`` section of the YAML (units stated)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from rollwing_ros.aeroelastic.config import ConfigError
from rollwing_ros.aeroelastic.units import to_si
from rollwing_ros.config.yamlfile import integer, mapping, number
from rollwing_ros.rig.faults import FaultSchedule
from rollwing_ros.rig.r30a_model import R30AModel
from rollwing_ros.rig.tunnel import TunnelModel

#: Upper bounds of the candidate friction laws (FrictionSpec): the load factor kappa, 1/Pa; the
#: Stribeck speed p_S, rad/s (above the interlock's roll-rate trip: no rate the rig reaches); the
#: viscous coefficient c_v, N m s/rad (0.1 N m at 1 rad/s, fifty times the sliding friction).
LOAD_FACTOR_MAX = 0.1
STRIBECK_SPEED_MAX = 100.0
VISCOUS_MAX = 0.1

#: The friction laws' keys: (upper bound, unit). Each is >= 0 and 0 turns it off.
FRICTION_LAWS = {
    "load_factor": (LOAD_FACTOR_MAX, "1/Pa"),
    "stribeck_speed": (STRIBECK_SPEED_MAX, "rad/s"),
    "viscous": (VISCOUS_MAX, "N*m*s/rad"),
}


@dataclass(frozen=True)
class FrictionSpec:
    """Breakaway (static) and sliding (kinetic) friction of the spindle, and two candidate
    friction laws, each off by default (0: the dry law of breakaway and sliding moments).

    Either moment may be given in N m; otherwise it is calibrated as the paper does (Eqs. 24-25)
    from a speed at r = 0: breakaway from the start speed U_d on a rising ramp, sliding from the
    stop speed on a falling ramp (on a slow ramp the wing stops where the aerodynamic moment at
    rest falls to the sliding friction). Calibration uses the total rolling moment of both wings.

    The moments are those at rest in still air (q = 0). The candidate laws (equations and
    sources in rollwing_ros.rig.loop):

    * ``load_factor`` kappa, 1/Pa, 0 .. 0.1: both moments times 1 + kappa q, q = rho U^2 / 2
      (Coulomb friction of a bearing loaded by the model's weight and the drag, which grows with
      q); a calibrated moment then is the moment at rest at its speed divided by 1 + kappa q
      there (rollwing_ros.rig.rig.calibrated_friction);
    * ``stribeck_speed`` p_S, rad/s, 0 .. 100 and ``viscous`` c_v, N m s/rad, 0 .. 0.1: rolling
      at rate p the moment is sign(p) [M_s + (M_b - M_s) exp(-(p/p_S)^2) + c_v |p|]; p_S = 0
      drops the exp term (sliding once rolling), c_v adds viscous friction.
    """

    breakaway_moment: float | None = None
    sliding_moment: float | None = None
    start_speed: float = 10.3
    stop_speed: float = 5.4
    calibration_gearing: float = 0.0
    load_factor: float = 0.0
    stribeck_speed: float = 0.0
    viscous: float = 0.0

    def __post_init__(self) -> None:
        """Both moments given: sliding above breakaway is refused, not clipped (a clipped value
        would run while the record said the other). A calibrated one is checked where it is
        calibrated (rollwing_ros.rig.rig.calibrated_friction). A law's value outside its bounds,
        or not a finite number, is refused naming its key."""
        for name in ("breakaway_moment", "sliding_moment"):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and v >= 0.0):
                raise ConfigError(f"friction.{name} must be >= 0 and finite (got {v})")
        for name, (hi, unit) in FRICTION_LAWS.items():
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not 0.0 <= v <= hi:
                raise ConfigError(f"friction.{name} must lie in 0..{hi:g} {unit} (got {v!r})")
        b, s = self.breakaway_moment, self.sliding_moment
        if b is not None and s is not None and s > b:
            raise ConfigError(
                f"friction.sliding_moment {s:g} N m is above friction.breakaway_moment {b:g} N m "
                "(sliding friction cannot exceed breakaway)"
            )


@dataclass(frozen=True)
class SafetyConfig:
    """The interlock's settings (``twin.safety``; SI), used by rollwing_ros.rig.safety.

    Attributes:
        command_timeout: s of sim time a command holds without a fresh one (0: no watchdog).
        wall_grace: s of wall time a lease also needs to lapse (see the module docstring).
        estop_deceleration: m/s^2, the fan's run-down rate limit on an emergency stop.
        trip_roll_rate: rad/s.
        trip_twist: rad.
        overspeed_margin: m/s above the hard top speed before the over-speed trip.
        reset_speed: m/s; an emergency stop can be reset only below this airspeed.
    """

    command_timeout: float = 2.0
    wall_grace: float = 1.0
    estop_deceleration: float = 3.0
    trip_roll_rate: float = 60.0
    trip_twist: float = 0.35
    overspeed_margin: float = 1.0
    reset_speed: float = 0.5

    def __post_init__(self) -> None:
        for name in (
            "command_timeout",
            "wall_grace",
            "estop_deceleration",
            "trip_roll_rate",
            "trip_twist",
            "overspeed_margin",
            "reset_speed",
        ):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"safety.{name} must be finite and >= 0 (got {v})")
        for name in ("estop_deceleration", "trip_roll_rate", "trip_twist"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"safety.{name} must be positive")


@dataclass(frozen=True)
class TwinConfig:
    """Everything of the twin that the paper's model does not have (SI)."""

    aero_model: str = "full"
    rom_modes: int = 64
    roll_inertia: float | None = None
    front_body_length: float = 0.15
    friction: FrictionSpec = field(default_factory=FrictionSpec)
    torsion_inertia: float = 0.0
    torsion_damping: float = 0.0
    tunnel: TunnelModel = field(default_factory=TunnelModel)
    max_deflection: float = math.radians(20.0)
    min_aero_speed: float = 0.5
    r30a: R30AModel = field(default_factory=R30AModel)
    safety: SafetyConfig = field(default_factory=SafetyConfig)
    #: Scheduled faults of the rig (rollwing_ros.rig.faults), each off (0) by default.
    faults: FaultSchedule = field(default_factory=FaultSchedule)

    def __post_init__(self) -> None:
        if self.aero_model not in ("full", "rom"):
            raise ConfigError(f"twin.aero_model must be full or rom (got {self.aero_model!r})")
        if self.rom_modes < 1:
            raise ConfigError(f"twin.rom_modes must be >= 1 (got {self.rom_modes})")
        if self.roll_inertia is not None and not (0.0 < self.roll_inertia < math.inf):
            raise ConfigError(f"twin.roll_inertia must be positive (got {self.roll_inertia})")
        if not (0.0 < self.max_deflection <= math.radians(45.0)):
            raise ConfigError("twin.max_deflection must lie in (0, 45] deg")
        if self.torsion_inertia < 0.0 or self.torsion_damping < 0.0:
            raise ConfigError("twin torsion inertia and damping must be >= 0")


def twin_from_dict(raw: dict[str, Any] | None) -> TwinConfig:
    """Parse the ``twin:`` mapping (absent keys take the defaults). Values are typed
    (rollwing_ros.config.yamlfile): a number must be a finite number, a sample count a whole
    number; an unknown key is refused."""
    if raw is None:
        return TwinConfig()
    if not isinstance(raw, dict):
        raise ConfigError(f"twin must be a mapping (got {raw!r})")
    try:
        unknown = set(raw) - set(TwinConfig.__dataclass_fields__)
        if unknown:
            raise ConfigError(f"twin: unknown keys {sorted(unknown)}")
        fr = mapping(raw, "friction", ConfigError, "twin.")
        tun = mapping(raw, "tunnel", ConfigError, "twin.")
        sen = mapping(raw, "r30a", ConfigError, "twin.")
        saf = mapping(raw, "safety", ConfigError, "twin.")
        flt = mapping(raw, "faults", ConfigError, "twin.")
        for section, got, known in (
            ("friction", fr, FrictionSpec.__dataclass_fields__),
            ("tunnel", tun, ("time_constant", "max_rate", "max_speed")),
            ("r30a", sen, R30AModel.__dataclass_fields__),
            ("faults", flt, FaultSchedule.__dataclass_fields__),
        ):
            extra = set(got) - set(known)
            if extra:
                raise ConfigError(f"twin.{section}: unknown keys {sorted(extra)}")
        default_sensor = R30AModel()
        sensor: dict[str, Any] = {}
        for k in sen:
            if isinstance(getattr(default_sensor, k), int):
                sensor[k] = integer(sen, k, 0, ConfigError, where="twin.r30a.")
            else:
                sensor[k] = number(sen, k, 0.0, ConfigError, where="twin.r30a.")
        aero_model = raw.get("aero_model", "full")
        if not isinstance(aero_model, str):
            raise ConfigError(f"twin.aero_model must be full or rom (got {aero_model!r})")
        return TwinConfig(
            aero_model=aero_model,
            rom_modes=integer(raw, "rom_modes", 64, ConfigError, lo=1, where="twin."),
            roll_inertia=(
                to_si(raw["roll_inertia"], ("kg*m^2",)) if "roll_inertia" in raw else None
            ),
            front_body_length=to_si(raw.get("front_body_length", 0.15), ("m", "cm")),
            friction=FrictionSpec(
                breakaway_moment=(
                    to_si(fr["breakaway_moment"], ("N*m", "kgf*m"))
                    if "breakaway_moment" in fr
                    else None
                ),
                sliding_moment=(
                    to_si(fr["sliding_moment"], ("N*m", "kgf*m"))
                    if "sliding_moment" in fr
                    else None
                ),
                start_speed=to_si(fr.get("start_speed", 10.3), ("m/s",)),
                stop_speed=to_si(fr.get("stop_speed", 5.4), ("m/s",)),
                calibration_gearing=number(
                    fr, "calibration_gearing", 0.0, ConfigError, where="twin.friction."
                ),
                **{key: _friction_law(fr, key) for key in FRICTION_LAWS},
            ),
            torsion_inertia=number(raw, "torsion_inertia", 0.0, ConfigError, where="twin."),
            torsion_damping=number(raw, "torsion_damping", 0.0, ConfigError, where="twin."),
            tunnel=TunnelModel(
                time_constant=number(tun, "time_constant", 1.5, ConfigError, where="twin.tunnel."),
                max_rate=number(tun, "max_rate", 1.0, ConfigError, where="twin.tunnel."),
                max_speed=to_si(tun.get("max_speed", 40.0), ("m/s",)),
            ),
            max_deflection=to_si(raw.get("max_deflection", 20.0), ("deg", "rad")),
            r30a=R30AModel(**sensor),
            safety=_safety(saf),
            faults=_faults(flt),
        )
    except ConfigError:
        raise
    except (KeyError, TypeError, ValueError) as err:
        raise ConfigError(f"twin: {type(err).__name__}: {err}") from err


def _friction_law(raw: dict[str, Any], key: str) -> float:
    """A friction law's value (``twin.friction.<key>``, 0 if absent): a bare number in its unit
    (FRICTION_LAWS) or ``{value: x, unit: <that unit>}``, finite, in 0 .. its bound."""
    hi, unit = FRICTION_LAWS[key]
    v = raw.get(key, 0.0)
    if isinstance(v, dict):
        if set(v) != {"value", "unit"} or v["unit"] != unit:
            raise ConfigError(
                f"twin.friction.{key} must be a number in {unit} or {{value: ..., unit: {unit}}} "
                f"(got {v!r})"
            )
        v = v["value"]
    return number({key: v}, key, 0.0, ConfigError, lo=0.0, hi=hi, where="twin.friction.")


def _safety(raw: dict[str, Any]) -> SafetyConfig:
    """The ``twin.safety`` mapping (units stated; absent keys take the defaults)."""
    units = {
        "command_timeout": ("s",),
        "wall_grace": ("s",),
        "estop_deceleration": ("m/s^2",),
        "trip_roll_rate": ("rad/s",),
        "trip_twist": ("rad", "deg"),
        "overspeed_margin": ("m/s",),
        "reset_speed": ("m/s",),
    }
    unknown = set(raw) - set(units)
    if unknown:
        raise ConfigError(f"twin.safety: unknown keys {sorted(unknown)}")
    return SafetyConfig(**{k: to_si(v, units[k]) for k, v in raw.items()})


def _faults(raw: dict[str, Any]) -> FaultSchedule:
    """The ``twin.faults`` mapping (absent keys take the defaults: every fault off): the times
    in s since the rig's reset (0: off), the jump an angle (rad or deg), the noise factor a bare
    number. A bad value is refused naming its key."""
    values: dict[str, float] = {}
    for key, v in raw.items():
        if key == "r30a_noise_factor":
            values[key] = number(raw, key, 4.0, ConfigError, where="twin.faults.")
            continue
        try:
            values[key] = to_si(v, ("rad", "deg") if key == "r30a_jump_angle" else ("s",))
        except ValueError as err:
            raise ConfigError(f"twin.faults.{key}: {err}") from err
    try:
        return FaultSchedule(**values)
    except ValueError as err:
        raise ConfigError(f"twin.{err}") from err
