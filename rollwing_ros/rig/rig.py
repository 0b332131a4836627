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
    (:func:`rollwing_ros.rig.friction.roll_step`); 2 q R is the rolling moment of both wings;
  * divergence: beyond the steady divergence lambda (the wing held, or rolling) the twin stops the
    aeroelastic update, holds its state and reports DIVERGED until lambda falls back below 98 % of it.

Signs: the state here is in the paper's frame (p > 0 raises the right wing); :meth:`Rig.rep103_roll`
gives the REP 103 roll (positive right wing down) that the R30A sees and ROS publishes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from rollwing_ros.aeroelastic.config import RigConfig
from rollwing_ros.aeroelastic.rom import ReducedOrderStepper
from rollwing_ros.aeroelastic.steady import SteadyAeroelastic
from rollwing_ros.aeroelastic.stepping import AeroStepper, FullOrderStepper
from rollwing_ros.rig.friction import DryFriction, roll_step
from rollwing_ros.rig.inertia import InertiaModel
from rollwing_ros.rig.r30a import R30AChannel, R30ASample
from rollwing_ros.rig.twin_config import TwinConfig

REGIME_STUCK = 0
REGIME_ROLLING = 1
REGIME_DIVERGED = 2


class CommandRejected(ValueError):
    """A command the rig refuses; the message is the reason (logged and counted by the node)."""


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


def calibrated_friction(steady: SteadyAeroelastic, cfg: RigConfig, twin: TwinConfig) -> DryFriction:
    """Breakaway and sliding moments from the start and stop speeds (Eqs. 24-25, both wings)."""
    spec = twin.friction

    def rest_moment(u: float) -> float:
        s = steady.solve(cfg.lam(u), cfg.eta_te, spec.calibration_gearing * cfg.eta_te,
                         spring_locked=cfg.spring_locked)
        return 2.0 * abs(float(s.moment_at_rest[0])) * cfg.dynamic_pressure_scale(u)

    breakaway = spec.breakaway_moment if spec.breakaway_moment is not None else rest_moment(spec.start_speed)
    sliding = spec.sliding_moment if spec.sliding_moment is not None else rest_moment(spec.stop_speed)
    return DryFriction(breakaway=breakaway, sliding=min(sliding, breakaway))


class Rig:
    """The wind-tunnel rig: one object, stepped by physical time, exposing its state."""

    def __init__(self, cfg: RigConfig, twin: TwinConfig, seed: int | None = 0):
        self.cfg = cfg
        self.twin = twin
        self.steady = SteadyAeroelastic(cfg.build_lattice(), cfg.elastic_axis)
        if twin.aero_model == "rom":
            self.aero: AeroStepper = ReducedOrderStepper(self.steady.aero, cfg.elastic_axis, twin.rom_modes)
        else:
            self.aero = FullOrderStepper(self.steady.aero, cfg.elastic_axis)
        self.inertia = twin.roll_inertia or InertiaModel(
            cfg.chord, cfg.span, cfg.fuselage_radius, front_body_length=twin.front_body_length
        ).roll_inertia()
        self.friction = calibrated_friction(self.steady, cfg, twin)
        self.lambda_divergence = (
            self.steady.divergence_lambda(rolling=False),
            self.steady.divergence_lambda(rolling=True),
        )
        self.sensor = R30AChannel(twin.r30a, seed)
        self.dx = self.steady.lattice.dx
        self.reset()

    # ---------------------------------------------------------------- commands
    def reset(self) -> None:
        """Tunnel off, wing at rest at zero roll angle, surfaces as configured."""
        self.t = 0.0
        self.u = 0.0
        self.u_set = 0.0
        self.phi = 0.0
        self.p = 0.0
        self.p_dot = 0.0
        self.alpha = 0.0
        self.alpha_rate = 0.0
        self.stuck = True
        self.diverged = False
        self.spring_locked = self.cfg.spring_locked
        self.eta_te = self.cfg.eta_te
        self.eta_le = self.cfg.eta_le
        self.m_aero = 0.0
        self.m_fric = 0.0
        self.m_twist = 0.0
        self.aero_u = 0.0  # airspeed the aerodynamic state is normalised with (0: at rest)
        self.aero.reset()
        self.sensor.reset(self.rep103_roll(self.phi))
        self._next_sample = self.sensor.period

    def set_airspeed(self, setpoint: float) -> None:
        """Tunnel speed setpoint, m/s (0 .. the tunnel's top speed)."""
        top = self.twin.tunnel.max_speed
        if not math.isfinite(setpoint):
            raise CommandRejected(f"airspeed setpoint {setpoint} is not finite")
        if setpoint < 0.0:
            raise CommandRejected(f"airspeed setpoint {setpoint} m/s is negative")
        if setpoint > top:
            raise CommandRejected(f"airspeed setpoint {setpoint} m/s is above the tunnel's {top} m/s")
        self.u_set = float(setpoint)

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
        self.eta_te, self.eta_le = float(eta_te), float(eta_le)

    def set_spring_locked(self, locked: bool) -> None:
        """Lock (rigid) or release (flexible) the torsion spring."""
        self.spring_locked = bool(locked)
        if locked:
            self.alpha = self.alpha_rate = 0.0

    # ---------------------------------------------------------------- state
    @staticmethod
    def rep103_roll(value: float) -> float:
        """Paper-frame roll quantity (p > 0 raises the right wing) in REP 103 (right wing down)."""
        return -value

    @property
    def regime(self) -> int:
        if self.diverged:
            return REGIME_DIVERGED
        return REGIME_STUCK if self.stuck else REGIME_ROLLING

    @property
    def lam(self) -> float:
        return self.cfg.lam(self.u) if self.u > 0.0 else 0.0

    def state(self) -> RigState:
        return RigState(self.t, self.u, self.u_set, self.phi, self.p, self.p_dot, self.alpha,
                        self.eta_te, self.eta_le, self.m_aero, self.m_fric, self.m_twist,
                        self.spring_locked, self.regime)

    # ---------------------------------------------------------------- stepping
    def advance(self, duration: float) -> list[R30ASample]:
        """Step the rig by ``duration`` seconds; returns the R30A samples taken meanwhile."""
        if not (math.isfinite(duration) and duration >= 0.0):
            raise ValueError(f"duration must be >= 0 (got {duration})")
        t_end = self.t + duration
        samples: list[R30ASample] = []
        while self.t < t_end - 1e-12:
            dt = self.dx * self.cfg.chord / self.u if self.u >= self.twin.min_aero_speed else math.inf
            dt = min(dt, self.sensor.period, t_end - self.t)
            phi0, t0 = self.phi, self.t
            self._step(dt)
            while self._next_sample <= self.t + 1e-12:
                frac = (self._next_sample - t0) / dt
                phi_s = phi0 + frac * (self.phi - phi0)
                samples.append(self.sensor.sample(self._next_sample, self.rep103_roll(phi_s)))
                self._next_sample += self.sensor.period
        return samples

    def _step(self, dt: float) -> None:
        cfg, tw = self.cfg, self.twin
        u = self.u
        aero_on = u >= tw.min_aero_speed
        lam = cfg.lam(u) if aero_on else 0.0
        limit = self.lambda_divergence[0 if self.stuck else 1]
        if aero_on and (lam >= limit or (self.diverged and lam >= 0.98 * limit)):
            self.diverged = True
        elif self.diverged:
            self.diverged = False
            self.aero.reset()
            self.aero_u = 0.0
        if aero_on and not self.diverged:
            self._aero_step(dt, u)
        elif not self.diverged:
            self.aero.reset()
            self.aero_u = 0.0
            self.m_aero = self.m_twist = 0.0
            p_new, self.stuck, self.m_fric = roll_step(self.p, self.stuck, 0.0, 0.0, self.inertia, dt,
                                                       self.friction)
            self._advance_roll(p_new, dt)
        self.t += dt
        self.u = tw.tunnel.advance(u, self.u_set, dt)

    def _aero_step(self, dt: float, u: float) -> None:
        cfg, tw = self.cfg, self.twin
        if self.aero_u > 0.0 and self.aero_u != u:
            self.aero.rescale(self.aero_u / u)
        self.aero_u = u
        q = cfg.dynamic_pressure_scale(u)
        k_bar = cfg.torsional_stiffness / q
        to_bar = cfg.chord / u  # p_bar = p c / U
        m = self.aero.predict(self.eta_te, self.eta_le)
        t0, ta, tp = float(m.base[0]), float(m.d_alpha[0]), float(m.d_p[0]) * to_bar
        r0, ra, rp = float(m.base[1]), float(m.d_alpha[1]), float(m.d_p[1]) * to_bar
        # alpha' = a0 + a1 p' from the torsion row (moments on q; p' in rad/s).
        if self.spring_locked:
            a0 = a1 = 0.0
        else:
            ia, ca = tw.torsion_inertia / (q * dt * dt), tw.torsion_damping / (q * dt)
            lhs = k_bar + ta + ia + ca
            a0 = (-t0 + ia * (self.alpha + self.alpha_rate * dt) + ca * self.alpha) / lhs
            a1 = -tp / lhs
        m0 = 2.0 * q * (r0 + ra * a0)
        m1 = 2.0 * q * (rp + ra * a1)
        p_new, self.stuck, self.m_fric = roll_step(self.p, self.stuck, m0, m1, self.inertia, dt,
                                                   self.friction)
        alpha_new = a0 + a1 * p_new
        self.m_aero = m0 + m1 * p_new
        self.m_twist = q * (t0 + ta * alpha_new + tp * p_new)
        self.aero.commit(alpha_new, p_new * to_bar)
        self.alpha_rate = (alpha_new - self.alpha) / dt
        self.alpha = alpha_new
        self._advance_roll(p_new, dt)

    def _advance_roll(self, p_new: float, dt: float) -> None:
        self.p_dot = (p_new - self.p) / dt
        self.phi += 0.5 * (self.p + p_new) * dt
        self.p = p_new
