# The rig's time loop as it was before the friction options (rollwing_ros/rig/loop.py at commit
# 94f1f50, verbatim but for cache=False: numba's cache of this copy would not see a change of the
# package's kernels it calls, which rollwing_ros.rig.warm clears only for the package). Only
# tests/rig/test_friction_laws.py uses it: the twin with the options at their defaults must
# give this loop's result to the last bit. Do not edit; delete it with that test.

"""The rig's time loop, compiled with numba: tunnel, unsteady aeroelastic step, torsion, rolling
dynamics with stick/slip, roll angle. :class:`rollwing_ros.rig.rig.Rig` documents the equations;
this module is their one implementation, run between two sensor samples per call.

State and parameters travel as float64 arrays indexed by the constants below (SI, paper frame:
p > 0 raises the right wing; flags are 0.0 or 1.0):

====================  ================================================================
state slot            meaning
====================  ================================================================
``T``                 time, s
``U``, ``U_SET``      airspeed and its setpoint, m/s
``PHI``, ``P``        roll angle, rad, and roll rate, rad/s
``P_DOT``             roll acceleration over the last step, rad/s^2
``ALPHA``             twist (torsion) of the wing, rad; ``ALPHA_RATE`` its rate, rad/s
``STUCK``             1 while friction holds the wing
``DIVERGED``          1 beyond the divergence lambda (the state is held)
``LOCKED``            1 with the torsion spring locked
``ETA_TE``, ``ETA_LE``  control-surface rotations, rad
``M_AERO``            aerodynamic rolling moment of both wings, N m
``M_FRIC``            friction moment, N m
``M_TWIST``           aerodynamic torsion moment on one wing, N m (nose down)
``AERO_U``            the airspeed the aerodynamic state is normalised by (0: cleared)
====================  ================================================================

====================  ================================================================
parameter slot        meaning
====================  ================================================================
``DX_C``              the aerodynamic step in distance, dx c, m (dt = dx c / U)
``CHORD``             c, m
``RHO_C3``            rho c^3 (q = rho U^2 c^3, N m)
``K_ALPHA``           torsional stiffness, N m/rad
``I_ROLL``            roll moment of inertia, kg m^2
``I_TORSION``         torsional inertia, kg m^2; ``C_TORSION`` torsional damping, N m s
``M_BREAK``           breakaway friction moment, N m; ``M_SLIDE`` sliding, N m
``TUN_TAU``           tunnel lag, s; ``TUN_RATE`` its rate limit, m/s^2; ``TUN_MAX`` top speed
``U_MIN``             airspeed below which the aerodynamics are off, m/s
``LAM_DIV_STUCK``     divergence lambda of the held wing; ``LAM_DIV_ROLL`` of the rolling one
``RELAX``             the last wake element's relaxation factor
``DT_MAX``            the longest step (the sensor period), s
====================  ================================================================
"""

from __future__ import annotations

from numba import njit

from rollwing_ros.aeroelastic.kernels import fo_commit, fo_predict, lti_predict, modal_commit
from rollwing_ros.rig.tunnel_law import tunnel_advance

# state slots
T, U, U_SET, PHI, P, P_DOT, ALPHA, ALPHA_RATE, STUCK, DIVERGED, LOCKED = range(11)
ETA_TE, ETA_LE, M_AERO, M_FRIC, M_TWIST, AERO_U = range(11, 17)
N_STATE = 17
# parameter slots
DX_C, CHORD, RHO_C3, K_ALPHA, I_ROLL, I_TORSION, C_TORSION, M_BREAK, M_SLIDE = range(9)
TUN_TAU, TUN_RATE, TUN_MAX, U_MIN, LAM_DIV_STUCK, LAM_DIV_ROLL, RELAX, DT_MAX = range(9, 17)
N_PAR = 17
# aerodynamic model kinds
FULL_ORDER, DENSE_LTI = 0, 1


@njit(cache=False)
def roll_step(p, stuck, m0, m1, inertia, dt, breakaway, sliding):  # type: ignore[no-untyped-def]
    """Implicit Euler step of I dp/dt = M_aero(p') - M_f with exact stick and slip.

    M_aero(p') = m0 + m1 p' (m1 < 0: roll damping). A stuck wing breaks away only when |m0| exceeds
    the breakaway moment; a rolling wing that would reverse within the step stops (p' = 0) and
    sticks if friction can hold it, so the rate never chatters through zero.
    Returns (p', stuck', friction moment).
    """
    for _ in range(2):
        if stuck:
            if abs(m0) <= breakaway:
                return 0.0, True, m0
            direction = 1.0 if m0 > 0.0 else -1.0
        else:
            direction = 1.0 if p > 0.0 else -1.0
        f = sliding * direction
        a = inertia / dt
        p_new = (a * p + m0 - f) / (a - m1)
        if p_new * direction > 0.0:
            return p_new, False, f
        p, stuck = 0.0, True  # stopped within the step: test breakaway from rest
    return 0.0, True, m0


@njit(cache=False)
def _advance_roll(st, p_new, stuck, f, dt):  # type: ignore[no-untyped-def]
    """Roll rate, stick flag, friction and roll angle (trapezoidal) after one step."""
    st[STUCK] = 1.0 if stuck else 0.0
    st[M_FRIC] = f
    st[P_DOT] = (p_new - st[P]) / dt
    st[PHI] += 0.5 * (st[P] + p_new) * dt
    st[P] = p_new


@njit(cache=False)
def run_until(st, par, kind, fo, lti, t_stop, next_sample, period, out_t, out_phi):  # type: ignore[no-untyped-def]
    """Advance the rig state ``st`` by whole aerodynamic steps (dx c/U each) until t >= t_stop.

    The roll angle at every sample instant passed meanwhile is interpolated within its step into
    out_t, out_phi. Returns (number of samples, next sample instant).
    """
    s, p_state, p_te, p_le, p_alpha, p_p, src, last, first, y0, ubuf = fo
    x, m_x, m_u, z_lti, f_u, theta, xbuf = lti
    n_out = 0
    while st[T] < t_stop - 1e-12:
        t_prev, phi_prev = st[T], st[PHI]
        u = st[U]
        aero_on = u >= par[U_MIN]
        dt = par[DX_C] / u if aero_on else par[DT_MAX]
        dt = min(dt, par[DT_MAX])
        q = par[RHO_C3] * u * u
        lam = q / par[K_ALPHA] if aero_on else 0.0
        limit = par[LAM_DIV_STUCK] if st[STUCK] > 0.5 else par[LAM_DIV_ROLL]
        if aero_on and (lam >= limit or (st[DIVERGED] > 0.5 and lam >= 0.98 * limit)):
            st[DIVERGED] = 1.0
        elif st[DIVERGED] > 0.5:
            st[DIVERGED] = 0.0
            st[AERO_U] = 0.0
        if st[DIVERGED] < 0.5 and aero_on:
            if st[AERO_U] == 0.0:
                s[:] = 0.0
                x[:] = 0.0
            elif st[AERO_U] != u:
                factor = st[AERO_U] / u
                s *= factor
                x *= factor
            st[AERO_U] = u
            to_bar = par[CHORD] / u
            if kind == FULL_ORDER:
                t0, r0 = fo_predict(s, p_state, p_te, p_le, st[ETA_TE], st[ETA_LE], y0)
                ta, tp, ra, rp = p_alpha[0], p_p[0] * to_bar, p_alpha[1], p_p[1] * to_bar
            else:
                t0, r0 = lti_predict(x, m_x, m_u, st[ETA_TE], st[ETA_LE])
                ta, tp, ra, rp = m_u[0, 0], m_u[0, 1] * to_bar, m_u[1, 0], m_u[1, 1] * to_bar
            # Torsion row: alpha' = a0 + a1 p' (quasi-static, or implicit Euler with I_a, c_a).
            a0 = 0.0
            a1 = 0.0
            if st[LOCKED] < 0.5:
                ia = par[I_TORSION] / (q * dt * dt)
                ca = par[C_TORSION] / (q * dt)
                lhs = par[K_ALPHA] / q + ta + ia + ca
                if lhs > 0.0:
                    a0 = (-t0 + ia * (st[ALPHA] + st[ALPHA_RATE] * dt) + ca * st[ALPHA]) / lhs
                    a1 = -tp / lhs
                else:  # no torsional stiffness left: divergence, the state is held
                    st[DIVERGED] = 1.0
            if st[DIVERGED] < 0.5:
                m0 = 2.0 * q * (r0 + ra * a0)
                m1 = 2.0 * q * (rp + ra * a1)
                p_new, stuck, f = roll_step(
                    st[P], st[STUCK] > 0.5, m0, m1, par[I_ROLL], dt, par[M_BREAK], par[M_SLIDE]
                )
                alpha_new = a0 + a1 * p_new
                st[M_AERO] = m0 + m1 * p_new
                st[M_TWIST] = q * (t0 + ta * alpha_new + tp * p_new)
                if kind == FULL_ORDER:
                    fo_commit(
                        s,
                        y0,
                        p_alpha,
                        p_p,
                        alpha_new,
                        p_new * to_bar,
                        src,
                        last,
                        first,
                        par[RELAX],
                        ubuf,
                    )
                else:
                    theta[0] = alpha_new
                    theta[1] = p_new * to_bar
                    theta[2] = st[ETA_TE]
                    theta[3] = st[ETA_LE]
                    modal_commit(x, z_lti, f_u, theta, xbuf)
                st[ALPHA_RATE] = (alpha_new - st[ALPHA]) / dt
                st[ALPHA] = alpha_new
                _advance_roll(st, p_new, stuck, f, dt)
        elif st[DIVERGED] < 0.5:
            st[AERO_U] = 0.0
            st[M_AERO] = 0.0
            st[M_TWIST] = 0.0
            p_new, stuck, f = roll_step(
                st[P], st[STUCK] > 0.5, 0.0, 0.0, par[I_ROLL], dt, par[M_BREAK], par[M_SLIDE]
            )
            _advance_roll(st, p_new, stuck, f, dt)
        st[T] += dt
        st[U] = tunnel_advance(u, st[U_SET], dt, par[TUN_TAU], par[TUN_RATE], par[TUN_MAX])
        while next_sample <= st[T] + 1e-12 and n_out < out_t.shape[0]:
            out_t[n_out] = next_sample
            out_phi[n_out] = phi_prev + (next_sample - t_prev) / dt * (st[PHI] - phi_prev)
            n_out += 1
            next_sample += period
    return n_out, next_sample
