"""The rig configuration: one dataclass, loaded from YAML, every unit stated (SI inside)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from rollwing_ros.aero.lattice import ControlSurface, HingeRule, Lattice, memory_problem
from rollwing_ros.aeroelastic.units import to_si
from rollwing_ros.config.yamlfile import boolean, integer, mapping, number, read_mapping, resolve

CONFIG_DIR = Path(__file__).resolve().parent.parent / "config"


class ConfigError(ValueError):
    """A rig configuration file that cannot be used; the message names the file and the field."""


@dataclass(frozen=True)
class LatticeConfig:
    """Vortex-lattice resolution (non-dimensional)."""

    km: int = 40
    kn: int = 10
    n_wake: int = 80
    relaxation: float = 0.992
    hinge_rule: HingeRule = "overlap"
    #: Factor on the lift of incidence (rollwing_ros.aero.lattice.Lattice.lift_slope_factor).
    lift_slope_factor: float = 1.0

    def __post_init__(self) -> None:
        """Refuse, before anything is allocated, a size whose model would not fit the memory
        bound (rollwing_ros.aero.lattice.MAX_LATTICE_BYTES)."""
        for name in ("km", "kn", "n_wake"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ConfigError(f"lattice.{name} must be a whole number >= 1 (got {v!r})")
        problem = memory_problem(self.km, self.kn, self.n_wake)
        if problem is not None:
            raise ConfigError(f"lattice: {problem}")


@dataclass(frozen=True)
class RigConfig:
    """Everything the aeroelastic model needs, in SI units.

    Attributes:
        name: configuration name.
        chord: c, m. span: l of each wing, m. fuselage_radius: r_f, m.
        te, le: control surfaces (None for none).
        elastic_axis: x_e/c.
        torsional_stiffness: K_alpha, N m/rad.
        spring_locked: the rigid case (spring locked, alpha = 0).
        friction_moment: M_d, N m (dry friction of the spindle, Eqs. 3-4).
        air_density: rho, kg/m^3 (not printed in the paper: standard sea-level air).
        eta_te: trailing-edge rotation, rad. gearing_ratio: r = eta_le/eta_te.
        lattice: resolution.
    """

    name: str
    chord: float
    span: float
    fuselage_radius: float
    te: ControlSurface | None
    le: ControlSurface | None
    elastic_axis: float
    torsional_stiffness: float
    spring_locked: bool = False
    friction_moment: float = 0.0
    air_density: float = 1.225
    eta_te: float = 0.0
    gearing_ratio: float = 0.0
    lattice: LatticeConfig = field(default_factory=LatticeConfig)
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("chord", "span", "torsional_stiffness", "air_density"):
            v = getattr(self, name)
            if not (v == v and 0.0 < v < float("inf")):
                raise ConfigError(f"{name} must be positive and finite (got {v})")
        if not (0.0 <= self.fuselage_radius < float("inf")):
            raise ConfigError(f"fuselage_radius must be >= 0 (got {self.fuselage_radius})")
        if not (0.0 <= self.elastic_axis <= 1.0):
            raise ConfigError(f"elastic_axis x_e/c must lie in [0, 1] (got {self.elastic_axis})")
        if not (0.0 <= self.friction_moment < float("inf")):
            raise ConfigError(f"friction_moment must be >= 0 (got {self.friction_moment})")

    @property
    def eta_le(self) -> float:
        """Leading-edge rotation eta_le = r eta_te, rad."""
        return self.gearing_ratio * self.eta_te

    def with_(self, **changes: Any) -> RigConfig:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    def build_lattice(self) -> Lattice:
        """The right wing's lattice, non-dimensional by c, with antisymmetric (rolling) images."""
        lc = self.lattice
        return Lattice.wing(
            span=self.span / self.chord,
            root=self.fuselage_radius / self.chord,
            km=lc.km,
            kn=lc.kn,
            n_wake=lc.n_wake,
            relaxation=lc.relaxation,
            images="antisymmetric",
            te=self.te,
            le=self.le,
            hinge_rule=lc.hinge_rule,
            lift_slope_factor=lc.lift_slope_factor,
        )

    def dynamic_pressure_scale(self, airspeed: float) -> float:
        """rho U^2 c^3, the scale of moments in Eqs. 5-6 (N m)."""
        return self.air_density * airspeed**2 * self.chord**3

    def lam(self, airspeed: float) -> float:
        """Non-dimensional dynamic pressure lambda = rho U^2 c^3 / K_alpha (Eq. 23)."""
        return self.dynamic_pressure_scale(airspeed) / self.torsional_stiffness

    def airspeed_at(self, lam: float) -> float:
        """The airspeed U at which lambda (Eq. 23) takes the given value, m/s."""
        return float((lam * self.torsional_stiffness / (self.air_density * self.chord**3)) ** 0.5)


def _surface(d: dict[str, Any] | None, where: str) -> ControlSurface | None:
    if d is None:
        return None
    if not isinstance(d, dict):
        raise ConfigError(f"{where} must be a mapping (got {d!r})")
    unknown = set(d) - {"chord_fraction", "span_start", "span_end", "effectiveness"}
    if unknown:
        raise ConfigError(f"{where}: unknown keys {sorted(unknown)}")
    if "chord_fraction" not in d:
        raise ConfigError(f"{where}.chord_fraction is missing")
    w = f"{where}."
    try:
        return ControlSurface(
            number(d, "chord_fraction", 0.0, ConfigError, where=w),
            number(d, "span_start", 0.0, ConfigError, where=w),
            number(d, "span_end", 1.0, ConfigError, where=w),
            number(d, "effectiveness", 1.0, ConfigError, where=w),
        )
    except ValueError as err:
        if isinstance(err, ConfigError):
            raise
        raise ConfigError(f"{where}: {err}") from err


def load_config(path: str | Path) -> RigConfig:
    """Load a rig configuration YAML (see rollwing_ros/config/*.yaml for the schema).

    A bare name (no suffix, no directory) is looked up in the package's config directory.
    Values are typed (rollwing_ros.config.yamlfile): ``spring_locked`` must be true or false, a
    number a finite number, a lattice size a whole number within the memory bound.

    Raises:
        ConfigError: naming the file and what is wrong with it.
    """
    p = resolve(path, CONFIG_DIR)
    raw = read_mapping(p, ConfigError)
    try:
        return from_dict(raw)
    except ConfigError as err:
        raise ConfigError(f"{p}: {err}") from err
    except (KeyError, TypeError, ValueError) as err:
        raise ConfigError(f"{p}: {type(err).__name__}: {err}") from err


#: The sections of a rig configuration file (anything else is a typo, not ignored).
SECTIONS = frozenset(
    {"name", "geometry", "surfaces", "structure", "friction", "air", "controls", "lattice", "twin"}
)


def from_dict(raw: dict[str, Any]) -> RigConfig:
    """Build a RigConfig from the YAML mapping (the ``twin`` section is kept in ``extra``)."""
    unknown = set(raw) - SECTIONS
    if unknown:
        raise ConfigError(f"unknown sections {sorted(unknown)}")
    for key in ("geometry", "structure"):
        if key not in raw:
            raise ConfigError(f"{key} is missing")
    g = mapping(raw, "geometry", ConfigError)
    s = mapping(raw, "surfaces", ConfigError)
    st = mapping(raw, "structure", ConfigError)
    ctl = mapping(raw, "controls", ConfigError)
    lat = mapping(raw, "lattice", ConfigError)
    hinge_rule = lat.get("hinge_rule", "overlap")
    if hinge_rule not in ("overlap", "collocation"):
        raise ConfigError(f"lattice.hinge_rule must be overlap or collocation (got {hinge_rule!r})")
    name = raw.get("name", "rig")
    if not isinstance(name, str):
        raise ConfigError(f"name must be a string (got {name!r})")
    return RigConfig(
        name=name,
        chord=to_si(g["chord"], ("m", "cm")),
        span=to_si(g["span"], ("m", "cm")),
        fuselage_radius=to_si(g["fuselage_radius"], ("m", "cm")),
        te=_surface(s.get("trailing_edge"), "surfaces.trailing_edge"),
        le=_surface(s.get("leading_edge"), "surfaces.leading_edge"),
        elastic_axis=number(st, "elastic_axis", 0.0, ConfigError, 0.0, 1.0, where="structure."),
        torsional_stiffness=to_si(st["torsional_stiffness"], ("N*m/rad", "kgf*m/rad")),
        spring_locked=boolean(st, "spring_locked", False, ConfigError, where="structure."),
        friction_moment=to_si(
            mapping(raw, "friction", ConfigError).get("moment", 0.0), ("N*m", "kgf*m")
        ),
        air_density=to_si(mapping(raw, "air", ConfigError).get("density", 1.225), ("kg/m^3",)),
        eta_te=to_si(ctl.get("eta_te", 0.0), ("rad", "deg")),
        gearing_ratio=number(ctl, "gearing_ratio", 0.0, ConfigError, where="controls."),
        lattice=LatticeConfig(
            km=integer(lat, "km", 40, ConfigError, lo=1, where="lattice."),
            kn=integer(lat, "kn", 10, ConfigError, lo=1, where="lattice."),
            n_wake=integer(lat, "n_wake", 80, ConfigError, lo=1, where="lattice."),
            relaxation=number(lat, "relaxation", 0.992, ConfigError, where="lattice."),
            hinge_rule=hinge_rule,
            lift_slope_factor=number(
                lat, "lift_slope_factor", 1.0, ConfigError, 0.01, 5.0, where="lattice."
            ),
        ),
        extra={k: v for k, v in raw.items() if k == "twin"},
    )
