"""The whole rig stepped by physical time: tunnel -> aeroelastic model -> rolling dynamics -> R30A.

Time stepping. The aerodynamic model is discrete in tau with d(tau) = dx, so each aerodynamic step
lasts dt = dx c / U at the airspeed of that step. When U changes between steps the non-dimensional
circulations (normalised by c U) are rescaled by U_old/U_new, which keeps the physical circulation
and so the wake. Below ``min_aero_speed`` the aerodynamics are off (rest state) and the dynamics
step by the sensor period.

Per step, with q = rho U^2 c^3 and the stepper's moments affine in (alpha', p_bar'):
  * torsion (Eq. 13, quasi-static as in the paper; or with torsional inertia I_a and damping c_a by
    implicit Euler): alpha' is affine in p_bar', or 0 with the spring locked;
  * roll: I dp/dt = 2 q R(alpha', p_bar') - M_f, implicit Euler with exact stick/slip
    (:func:`rollwing_ros.rig.loop.roll_step`); 2 q R is the rolling moment of both wings; M_f the
    spindle's friction (:class:`DryFriction`: breakaway and sliding, by default; optionally
    load-dependent and with a Stribeck curve and viscous part, see rollwing_ros.rig.loop);
  * divergence: beyond the steady divergence lambda of the held wing (with inertia the roll rate
    cannot relieve the twist) the twin stops the aeroelastic update, holds its state and reports
    DIVERGED until lambda falls back below 98 % of it.

Signs: the state here is in the paper's frame (p > 0 raises the right wing);
:func:`rollwing_ros.rig.signs.rep103_roll` (also ``Rig.rep103_roll``) gives the REP 103 roll
(positive right wing down) that the R30A sees and ROS publishes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from rollwing_ros.aeroelastic.config import ConfigError, RigConfig
from rollwing_ros.aeroelastic.friction import rest_moment
from rollwing_ros.aeroelastic.rom import ReducedOrderStepper
from rollwing_ros.aeroelastic.steady import SteadyAeroelastic
from rollwing_ros.aeroelastic.stepping import FullOrderStepper
from rollwing_ros.rig import loop as rl
from rollwing_ros.rig.commands import CommandRejected
from rollwing_ros.rig.inertia import InertiaModel
from rollwing_ros.rig.r30a import R30ABatch, R30AChannel
from rollwing_ros.rig.signs import rep103_roll
from rollwing_ros.rig.tunnel import TunnelModel
from rollwing_ros.rig.twin_config import FRICTION_LAWS, TwinConfig

REGIME_STUCK = 0
REGIME_ROLLING = 1
REGIME_DIVERGED = 2


#: RigState's float fields and the slots of the loop's state they read.
_STATE_SLOTS = {
    "time": rl.T,
    "airspeed": rl.U,
    "airspeed_setpoint": rl.U_SET,
    "roll_angle": rl.PHI,
    "roll_rate": rl.P,
    "roll_acceleration": rl.P_DOT,
    "twist": rl.ALPHA,
    "eta_te": rl.ETA_TE,
    "eta_le": rl.ETA_LE,
    "aero_roll_moment": rl.M_AERO,
    "friction_moment": rl.M_FRIC,
    "twist_moment": rl.M_TWIST,
}


@dataclass(frozen=True)
class RigState:
    """The rig's true state (SI, paper sign for roll)."""

    time: float
    airspeed: float
    airspeed_setpoint: float
    roll_angle: float
    roll_rate: float
    roll_acceleration: float
    twist: float
    eta_te: float
    eta_le: float
    aero_roll_moment: float
    friction_moment: float
    twist_moment: float
    spring_locked: bool
    regime: int


@dataclass(frozen=True)
class DryFriction:
    """The spindle's friction: Coulomb friction with a breakaway moment above the sliding moment
    (N m, at rest in still air, q = 0), and the candidate laws, each off (0) by default:

    * ``load_factor`` kappa, 1/Pa (0 .. 0.1): both moments times 1 + kappa q, q = rho U^2 / 2 at
      the airspeed of the step (Coulomb: friction proportional to the bearings' load, the
      model's weight plus the drag, which is proportional to q; kappa = drag per q / weight);
    * ``stribeck_speed`` p_S, rad/s, and ``viscous`` c_v, N m s/rad: rolling at rate p the
      moment is sign(p) [M_s + (M_b - M_s) exp(-(p/p_S)^2) + c_v |p|] (the Stribeck curve,
      Armstrong-Helouvry et al., Automatica 30(7), 1994; p_S = 0: no exp term).

    The stick rule is unchanged: at rest the wing holds while |M_aero| <= M_b (1 + kappa q).
    rollwing_ros.rig.loop has the equations; /rig/description's ``in_force`` records
    ``breakaway`` and ``sliding`` (the moments at q = 0), its parameters the factor and p_S, c_v.
    """

    breakaway: float
    sliding: float
    load_factor: float = 0.0
    stribeck_speed: float = 0.0
    viscous: float = 0.0

    def __post_init__(self) -> None:
        if not (0.0 <= self.sliding <= self.breakaway < float("inf")):
            raise ValueError(
                f"friction needs 0 <= sliding <= breakaway (got {self.sliding}, {self.breakaway})"
            )
        for name, (hi, unit) in FRICTION_LAWS.items():
            v = getattr(self, name)
            if not (0.0 <= v <= hi):
                raise ValueError(f"friction.{name} must lie in 0..{hi:g} {unit} (got {v})")

    def load(self, air_density: float, airspeed: float) -> float:
        """The factor on both moments at this airspeed, 1 + kappa rho U^2 / 2 (1.0 unloaded)."""
        # (the kernel's arithmetic: rollwing_ros.rig.loop's LOAD_Q slot times U^2)
        return 1.0 + 0.5 * air_density * self.load_factor * airspeed * airspeed


def calibrated_friction(steady: SteadyAeroelastic, cfg: RigConfig, twin: TwinConfig) -> DryFriction:
    """Breakaway and sliding moments from the start and stop speeds (Eqs. 24-25, both wings:
    twice the right wing's moment at rest, rollwing_ros.aeroelastic.friction.rest_moment, at
    eta_le = calibration_gearing eta_te), unless the twin gives them; the friction laws as the
    twin gives them.

    With a load factor kappa a calibrated moment is the one at q = 0 that is in force at its
    speed, the moment at rest there divided by 1 + kappa q: the wing still starts at the start
    speed and (on a slow ramp, dry law) stops at the stop speed. The stop speed calibrates the
    dry law: with a Stribeck curve the friction rises towards breakaway as the wing slows, and it
    stops at another speed (give friction.sliding_moment then)."""
    spec = twin.friction
    law = DryFriction(
        0.0, 0.0, spec.load_factor, spec.stribeck_speed, spec.viscous
    )  # (validates the law)

    def both_wings_at_rest(u: float) -> float:
        eta_le = spec.calibration_gearing * cfg.eta_te
        m = 2.0 * abs(rest_moment(steady, cfg, u, cfg.eta_te, eta_le, cfg.spring_locked))
        return m if spec.load_factor == 0.0 else m / law.load(cfg.air_density, u)

    breakaway = (
        spec.breakaway_moment
        if spec.breakaway_moment is not None
        else both_wings_at_rest(spec.start_speed)
    )
    sliding = (
        spec.sliding_moment
        if spec.sliding_moment is not None
        else both_wings_at_rest(spec.stop_speed)
    )
    if sliding > breakaway:
        # refused, not clipped: a clipped sliding moment ran while /rig/description said the other
        def source(given: float | None, speed: str, value: float) -> str:
            return "given" if given is not None else f"calibrated from {speed} {value:g} m/s"

        raise ConfigError(
            f"friction.sliding_moment {sliding:.4g} N m "
            f"({source(spec.sliding_moment, 'friction.stop_speed', spec.stop_speed)}) is above "
            f"friction.breakaway_moment {breakaway:.4g} N m "
            f"({source(spec.breakaway_moment, 'friction.start_speed', spec.start_speed)}): "
            "sliding friction cannot exceed breakaway"
        )
    return replace(law, breakaway=breakaway, sliding=sliding)


class Rig:
    """The wind-tunnel rig: one object, stepped by physical time, exposing its state."""

    def __init__(self, cfg: RigConfig, twin: TwinConfig, seed: int | None = 0):
        self.cfg = cfg
        self.twin = twin
        self.steady = SteadyAeroelastic(cfg.build_lattice(), cfg.elastic_axis)
        # The compiled loop takes both model forms' arrays; the one not in use gets placeholders.
        if twin.aero_model == "rom":
            self._kind = rl.DENSE_LTI
            rom = ReducedOrderStepper(self.steady.aero, cfg.elastic_axis, twin.rom_modes)
            self._lti = rom.kernel_arrays()
            self._fo = FullOrderStepper.placeholder_kernel_arrays()
        else:
            self._kind = rl.FULL_ORDER
            self._fo = FullOrderStepper(self.steady.aero, cfg.elastic_axis).kernel_arrays()
            self._lti = ReducedOrderStepper.placeholder_kernel_arrays()
        self.inertia = (
            twin.roll_inertia
            or InertiaModel(
                cfg.chord, cfg.span, cfg.fuselage_radius, front_body_length=twin.front_body_length
            ).roll_inertia()
        )
        self.friction = calibrated_friction(self.steady, cfg, twin)
        # With roll inertia the roll rate cannot follow the twist instantly, so the torsion sees
        # p held: the rig diverges where the held wing does, whether it rolls or not. (The paper's
        # zero-inertia wing rolling freely would be statically stable up to a higher lambda.)
        lam_d = self.steady.divergence_lambda(rolling=False)
        self.lambda_divergence = (lam_d, lam_d)
        self.sensor = R30AChannel(twin.r30a, seed)
        par = np.zeros(rl.N_PAR)
        par[rl.DX_C] = self.steady.lattice.dx * cfg.chord
        par[rl.CHORD] = cfg.chord
        par[rl.RHO_C3] = cfg.air_density * cfg.chord**3
        par[rl.K_ALPHA] = cfg.torsional_stiffness
        par[rl.I_ROLL] = self.inertia
        par[rl.I_TORSION] = twin.torsion_inertia
        par[rl.C_TORSION] = twin.torsion_damping
        par[rl.M_BREAK] = self.friction.breakaway
        par[rl.M_SLIDE] = self.friction.sliding
        par[rl.LOAD_Q] = 0.5 * cfg.air_density * self.friction.load_factor
        par[rl.P_STRIBECK] = self.friction.stribeck_speed
        par[rl.C_VISCOUS] = self.friction.viscous
        par[rl.TUN_TAU] = twin.tunnel.time_constant
        par[rl.TUN_RATE] = twin.tunnel.max_rate
        par[rl.TUN_MAX] = twin.tunnel.max_speed
        par[rl.U_MIN] = twin.min_aero_speed
        par[rl.LAM_DIV_STUCK], par[rl.LAM_DIV_ROLL] = self.lambda_divergence
        par[rl.RELAX] = self.steady.lattice.relaxation
        par[rl.DT_MAX] = self.sensor.period
        self._par = par
        self._st = np.zeros(rl.N_STATE)
        self._out_t, self._out_phi = np.zeros(64), np.zeros(64)
        self.reset()

    # ---------------------------------------------------------------- commands
    def reset(self) -> None:
        """Tunnel off, wing at rest at zero roll angle, surfaces and spring as configured."""
        st = self._st
        st[:] = 0.0
        st[rl.STUCK] = 1.0
        st[rl.LOCKED] = 1.0 if self.cfg.spring_locked else 0.0
        st[rl.ETA_TE], st[rl.ETA_LE] = self.cfg.eta_te, self.cfg.eta_le
        self._fo[0][:] = 0.0
        self._lti[0][:] = 0.0
        self.sensor.reset(0.0)
        self._samples = 0  # R30A samples taken since the reset
        self._next_sample = self.sensor.period

    def set_airspeed(self, setpoint: float) -> None:
        """Tunnel speed setpoint, m/s (0 .. the tunnel's top speed)."""
        top = self.twin.tunnel.max_speed
        if not math.isfinite(setpoint):
            raise CommandRejected(f"airspeed setpoint {setpoint} is not finite")
        if setpoint < 0.0:
            raise CommandRejected(f"airspeed setpoint {setpoint} m/s is negative")
        if setpoint > top:
            raise CommandRejected(
                f"airspeed setpoint {setpoint} m/s is above the tunnel's {top} m/s"
            )
        self._st[rl.U_SET] = float(setpoint)

    def set_measured_airspeed(self, airspeed: float) -> None:
        """Put the tunnel's airspeed at a measured value now (m/s, clipped to 0 .. the tunnel's
        top speed): a shadow drives the twin's tunnel with the rig's measurement between the
        twin's own lag and rate limit (rollwing_ros.shadow_live.twin)."""
        if not math.isfinite(airspeed):
            raise CommandRejected(f"measured airspeed {airspeed} is not finite")
        self._st[rl.U] = min(max(float(airspeed), 0.0), self.twin.tunnel.max_speed)

    def set_surfaces(self, eta_te: float, eta_le: float) -> None:
        """Control-surface rotations, rad (each within +-max_deflection)."""
        lim = self.twin.max_deflection
        for name, v in (("eta_te", eta_te), ("eta_le", eta_le)):
            if not math.isfinite(v):
                raise CommandRejected(f"{name} {v} is not finite")
            if abs(v) > lim:
                raise CommandRejected(
                    f"{name} {math.degrees(v):.2f} deg is beyond the +-{math.degrees(lim):.1f} deg limit"
                )
        self._st[rl.ETA_TE], self._st[rl.ETA_LE] = float(eta_te), float(eta_le)

    def set_spring_locked(self, locked: bool) -> None:
        """Lock (rigid) or release (flexible) the torsion spring."""
        self._st[rl.LOCKED] = 1.0 if locked else 0.0
        if locked:
            self._st[rl.ALPHA] = self._st[rl.ALPHA_RATE] = 0.0

    def set_friction(
        self,
        breakaway: float,
        sliding: float,
        *,
        load_factor: float | None = None,
        stribeck_speed: float | None = None,
        viscous: float | None = None,
    ) -> None:
        """Breakaway and sliding friction moments, N m at q = 0 (0 <= sliding <= breakaway), and
        optionally the friction laws (:class:`DryFriction`; None keeps the one in force)."""
        old = self.friction
        try:
            self.friction = DryFriction(
                breakaway=float(breakaway),
                sliding=float(sliding),
                load_factor=old.load_factor if load_factor is None else float(load_factor),
                stribeck_speed=(
                    old.stribeck_speed if stribeck_speed is None else float(stribeck_speed)
                ),
                viscous=old.viscous if viscous is None else float(viscous),
            )
        except ValueError as err:
            raise CommandRejected(str(err)) from err
        f, par = self.friction, self._par
        par[rl.M_BREAK], par[rl.M_SLIDE] = f.breakaway, f.sliding
        par[rl.LOAD_Q] = 0.5 * self.cfg.air_density * f.load_factor
        par[rl.P_STRIBECK], par[rl.C_VISCOUS] = f.stribeck_speed, f.viscous

    def set_roll_inertia(self, inertia: float) -> None:
        """Roll moment of inertia, kg m^2 (> 0)."""
        if not (math.isfinite(inertia) and inertia > 0.0):
            raise CommandRejected(f"roll inertia must be positive and finite (got {inertia})")
        self.inertia = float(inertia)
        self._par[rl.I_ROLL] = self.inertia

    def set_tunnel(self, tunnel: TunnelModel) -> None:
        """Tunnel dynamics (lag, rate limit, top speed); the setpoint is clipped to the new top."""
        self.twin = replace(self.twin, tunnel=tunnel)
        self._par[rl.TUN_TAU], self._par[rl.TUN_RATE] = tunnel.time_constant, tunnel.max_rate
        self._par[rl.TUN_MAX] = tunnel.max_speed
        self._st[rl.U_SET] = min(self._st[rl.U_SET], tunnel.max_speed)

    def set_max_deflection(self, limit: float) -> None:
        """Surface deflection limit, rad (0, 45 deg]."""
        if not (0.0 < limit <= math.radians(45.0)):
            raise CommandRejected(
                f"deflection limit must lie in (0, 45] deg (got {math.degrees(limit)})"
            )
        self.twin = replace(self.twin, max_deflection=float(limit))

    # ---------------------------------------------------------------- state
    rep103_roll = staticmethod(rep103_roll)

    @property
    def time(self) -> float:
        return float(self._st[rl.T])

    @property
    def regime(self) -> int:
        st = self._st
        if st[rl.DIVERGED] > 0.5:
            return REGIME_DIVERGED
        return REGIME_STUCK if st[rl.STUCK] > 0.5 else REGIME_ROLLING

    def state(self) -> RigState:
        st = self._st
        return RigState(
            **{name: float(st[i]) for name, i in _STATE_SLOTS.items()},
            spring_locked=bool(st[rl.LOCKED] > 0.5),
            regime=self.regime,
        )

    def watched(self) -> tuple[int, float, float, float]:
        """(regime, roll rate, twist, airspeed) now: what the interlock checks after every
        chunk, without building the whole RigState."""
        st = self._st
        return self.regime, float(st[rl.P]), float(st[rl.ALPHA]), float(st[rl.U])

    # ---------------------------------------------------------------- stepping
    def advance(self, duration: float) -> R30ABatch:
        """Step the rig by at least ``duration`` seconds (whole aerodynamic steps: the rig's time
        may pass the target by less than one step); returns the R30A samples taken meanwhile."""
        if not (math.isfinite(duration) and duration >= 0.0):
            raise ValueError(f"duration must be >= 0 (got {duration})")
        st = self._st
        n_max = int(duration / self.sensor.period) + 4
        if self._out_t.shape[0] < n_max:
            self._out_t, self._out_phi = np.zeros(n_max), np.zeros(n_max)
        n, _ = rl.run_until(
            st,
            self._par,
            self._kind,
            self._fo,
            self._lti,
            st[rl.T] + duration,
            self._next_sample,
            self.sensor.period,
            self._out_t,
            self._out_phi,
        )
        # The next sample instant is k times the period, a count rather than the kernel's running
        # sum of floats, which drifts by nanoseconds from k / rate over 10^6 samples (17 ns at
        # 1000 s): stamps stay on the grid of the rate however long the twin runs.
        self._samples += n
        self._next_sample = (self._samples + 1) * self.sensor.period
        return self.sensor.sample_batch(self._out_t[:n], self.rep103_roll(self._out_phi[:n]))
