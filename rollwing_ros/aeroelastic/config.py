"""The rig configuration: one dataclass, loaded from YAML, every unit stated (SI inside)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from rollwing_ros.aero.lattice import ControlSurface, HingeRule, Lattice
from rollwing_ros.aeroelastic.units import to_si
from rollwing_ros.config.yamlfile import read_mapping, resolve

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
    try:
        return ControlSurface(
            float(d["chord_fraction"]),
            float(d.get("span_start", 0.0)),
            float(d.get("span_end", 1.0)),
            float(d.get("effectiveness", 1.0)),
        )
    except (KeyError, TypeError, ValueError) as err:
        raise ConfigError(f"{where}: {err}") from err


def load_config(path: str | Path) -> RigConfig:
    """Load a rig configuration YAML (see rollwing_ros/config/*.yaml for the schema).

    A bare name (no suffix, no directory) is looked up in the package's config directory.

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


def from_dict(raw: dict[str, Any]) -> RigConfig:
    """Build a RigConfig from the YAML mapping."""
    g, s, st = raw["geometry"], raw.get("surfaces", {}), raw["structure"]
    ctl = raw.get("controls", {})
    lat = raw.get("lattice", {})
    return RigConfig(
        name=str(raw.get("name", "rig")),
        chord=to_si(g["chord"], ("m", "cm")),
        span=to_si(g["span"], ("m", "cm")),
        fuselage_radius=to_si(g["fuselage_radius"], ("m", "cm")),
        te=_surface(s.get("trailing_edge"), "surfaces.trailing_edge"),
        le=_surface(s.get("leading_edge"), "surfaces.leading_edge"),
        elastic_axis=float(st["elastic_axis"]),
        torsional_stiffness=to_si(st["torsional_stiffness"], ("N*m/rad", "kgf*m/rad")),
        spring_locked=bool(st.get("spring_locked", False)),
        friction_moment=to_si(raw.get("friction", {}).get("moment", 0.0), ("N*m", "kgf*m")),
        air_density=to_si(raw.get("air", {}).get("density", 1.225), ("kg/m^3",)),
        eta_te=to_si(ctl.get("eta_te", 0.0), ("rad", "deg")),
        gearing_ratio=float(ctl.get("gearing_ratio", 0.0)),
        lattice=LatticeConfig(
            km=int(lat.get("km", 40)),
            kn=int(lat.get("kn", 10)),
            n_wake=int(lat.get("n_wake", 80)),
            relaxation=float(lat.get("relaxation", 0.992)),
            hinge_rule=lat.get("hinge_rule", "overlap"),
        ),
        extra={
            k: v
            for k, v in raw.items()
            if k
            not in {
                "name",
                "geometry",
                "surfaces",
                "structure",
                "friction",
                "air",
                "controls",
                "lattice",
            }
        },
    )
