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
``M_BREAK``           breakaway friction moment, N m; ``M_SLIDE`` sliding, N m (both at q = 0)
``TUN_TAU``           tunnel lag, s; ``TUN_RATE`` its rate limit, m/s^2; ``TUN_MAX`` top speed
``U_MIN``             airspeed below which the aerodynamics are off, m/s
``LAM_DIV_STUCK``     divergence lambda of the held wing; ``LAM_DIV_ROLL`` of the rolling one
``RELAX``             the last wake element's relaxation factor
``DT_MAX``            the longest step (the sensor period), s
``LOAD_Q``            kappa rho / 2, s^2/m^2: both friction moments are times 1 + LOAD_Q U^2
``P_STRIBECK``        Stribeck speed p_S, rad/s (0: dry law); ``C_VISCOUS`` c_v, N m s/rad
====================  ================================================================

Friction (the spindle; all three options 0 give the dry law of breakaway and sliding moments):

* load: both moments are M (1 + kappa q), q = rho U^2 / 2 at the step's airspeed. Coulomb's law
  (friction proportional to the normal load): the bearings carry the model's weight and the
  aerodynamic drag, which at fixed surfaces is proportional to q, so the moment grows linearly
  with q; kappa = (drag per q) / weight for a drag-loaded bearing.
* rolling at rate p the friction moment is sign(p) [M_s + (M_b - M_s) exp(-(p/p_S)^2) + c_v |p|],
  the Stribeck curve of static, Coulomb and viscous parts (Armstrong-Helouvry, Dupont & Canudas
  de Wit, "A survey of models, analysis tools and compensation methods for the control of
  machines with friction", Automatica 30(7), 1994); p_S = 0 drops the exp term (sliding once
  rolling). At rest the stick rule is unchanged: stuck while |M_aero| <= M_b (1 + kappa q).
"""

from __future__ import annotations

import math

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
LOAD_Q, P_STRIBECK, C_VISCOUS = range(17, 20)
N_PAR = 20
# aerodynamic model kinds
FULL_ORDER, DENSE_LTI = 0, 1


#: The largest value of x exp(-x^2) (at x = 1/sqrt 2): 1/sqrt(2 e).
_PHI_MAX = 1.0 / math.sqrt(2.0 * math.e)


@njit(cache=True)
def friction_law(speed, breakaway, sliding, stribeck, viscous):  # type: ignore[no-untyped-def]
    """The friction moment's size rolling at |p| = ``speed`` > 0, N m: the Stribeck curve
    M_s + (M_b - M_s) exp(-(speed/p_S)^2) + c_v speed (p_S = ``stribeck`` 0: no exp term)."""
    m = sliding + viscous * speed
    if stribeck > 0.0:
        x = speed / stribeck
        m += (breakaway - sliding) * math.exp(-x * x)
    return m


@njit(cache=True)
def _slip_residual(s, a, b, drop, sliding, stribeck, viscous):  # type: ignore[no-untyped-def]
    """g(s) = a s + F(s) - b of the Stribeck law and its derivative (p_S > 0)."""
    x = s / stribeck
    e = drop * math.exp(-x * x)
    return a * s + sliding + viscous * s + e - b, a + viscous - 2.0 * x / stribeck * e


@njit(cache=True)
def _bracketed_root(lo, hi, guess, a, b, drop, sliding, stribeck, viscous):  # type: ignore[no-untyped-def]
    """The root of g (_slip_residual) in [lo, hi], where g(lo) and g(hi) differ in sign (g(hi)
    may be 0): Newton from ``guess``, a bisection step whenever Newton leaves the bracket; to the
    last bits (a Newton step below 2 ulp, or a bracket of 2 ulp)."""
    g_lo = _slip_residual(lo, a, b, drop, sliding, stribeck, viscous)[0]
    s = guess if lo < guess < hi else 0.5 * (lo + hi)
    for _ in range(200):
        g, dg = _slip_residual(s, a, b, drop, sliding, stribeck, viscous)
        if g == 0.0:
            return s
        if (g < 0.0) == (g_lo < 0.0):
            lo = s
        else:
            hi = s
        s_new = s - g / dg if dg != 0.0 else 0.5 * (lo + hi)
        if not (lo < s_new < hi):
            s_new = 0.5 * (lo + hi)
        if abs(s_new - s) <= 4.4e-16 * abs(s_new) or hi - lo <= 4.4e-16 * hi:
            return s_new
        s = s_new
    return s


@njit(cache=True)
def _phi_inverse(c, lo, hi):  # type: ignore[no-untyped-def]
    """x in [lo, hi] with x exp(-x^2) = c, on one monotone branch (bisection)."""
    rising = lo < math.sqrt(0.5)
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if (mid * math.exp(-mid * mid) < c) == rising:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@njit(cache=True)
def slip_speed(a, b, breakaway, sliding, stribeck, viscous, s_prev):  # type: ignore[no-untyped-def]
    """The speed s > 0 that solves a s + F(s) = b, F the Stribeck law (friction_law, p_S > 0),
    nearest ``s_prev``; 0.0 if there is none.

    The implicit Euler step of a rolling wing, a (p' - p) = m0 + m1 p' - d F(p' d) with
    a = I/dt and s = p' d in the rolling direction d, is this with a - m1 for ``a`` and
    d (a p + m0) for ``b``. g(s) = a s + F(s) - b has g' = a + c_v - 2 (M_b - M_s) phi(s/p_S)/p_S,
    phi(x) = x exp(-x^2) unimodal: g' < 0 at most on one interval (s1, s2) around p_S/sqrt 2, where
    phi exceeds (a + c_v) p_S / (2 (M_b - M_s)). So g rises on [0, s1], falls on [s1, s2], rises
    on [s2, inf): at most one root on each piece, each found by a safeguarded Newton step; without
    a falling piece (the usual case: a = I/dt dwarfs the Stribeck drop's slope) s1 = s2 = 0.
    """
    drop = breakaway - sliding
    av = a + viscous
    s1 = s2 = 0.0
    c = av * stribeck / (2.0 * drop)
    if c < _PHI_MAX:
        x_hi = 1.0
        while x_hi * math.exp(-x_hi * x_hi) > c:
            x_hi *= 2.0
        s1 = stribeck * _phi_inverse(c, 0.0, math.sqrt(0.5))
        s2 = stribeck * _phi_inverse(c, math.sqrt(0.5), x_hi)
    g0 = breakaway - b  # g(0): F(0) = M_b
    g1 = _slip_residual(s1, a, b, drop, sliding, stribeck, viscous)[0]
    g2 = _slip_residual(s2, a, b, drop, sliding, stribeck, viscous)[0]
    best = 0.0
    if s1 > 0.0 and g0 < 0.0 <= g1:
        best = _bracketed_root(0.0, s1, s_prev, a, b, drop, sliding, stribeck, viscous)
    if s2 > s1 and g1 > 0.0 >= g2:
        r = _bracketed_root(s1, s2, s_prev, a, b, drop, sliding, stribeck, viscous)
        if best == 0.0 or abs(r - s_prev) < abs(best - s_prev):
            best = r
    if g2 < 0.0:
        # g(s) >= av s + M_s - b: not negative from (b - M_s)/av on
        hi = max(s2, (b - sliding) / av)
        while _slip_residual(hi, a, b, drop, sliding, stribeck, viscous)[0] < 0.0:
            hi = 2.0 * hi + stribeck
        r = _bracketed_root(s2, hi, s_prev, a, b, drop, sliding, stribeck, viscous)
        if best == 0.0 or abs(r - s_prev) < abs(best - s_prev):
            best = r
    return best


@njit(cache=True)
def roll_step(p, stuck, m0, m1, inertia, dt, breakaway, sliding, stribeck=0.0, viscous=0.0):  # type: ignore[no-untyped-def]
    """Implicit Euler step of I dp/dt = M_aero(p') - M_f with exact stick and slip.

    M_aero(p') = m0 + m1 p' (m1 < 0: roll damping). A stuck wing breaks away only when |m0| exceeds
    the breakaway moment; a rolling wing that would reverse within the step stops (p' = 0) and
    sticks if friction can hold it, so the rate never chatters through zero.

    Rolling, M_f = sign(p') F(|p'|) with F the Stribeck law (friction_law): with p_S
    (``stribeck``) 0, F = M_s + c_v |p'| and the step is solved in closed form (with c_v 0 exactly
    the dry law's arithmetic); with p_S > 0 by slip_speed, the root nearest the previous rate.
    No root rolling on in the step's direction: the wing stops and the stick rule decides.
    ``breakaway`` and ``sliding`` are the moments in force (the load factor applied).
    Returns (p', stuck', friction moment).
    """
    for _ in range(2):
        if stuck:
            if abs(m0) <= breakaway:
                return 0.0, True, m0
            direction = 1.0 if m0 > 0.0 else -1.0
        else:
            direction = 1.0 if p > 0.0 else -1.0
        a = inertia / dt
        if stribeck > 0.0 and breakaway > sliding:
            s = slip_speed(
                a - m1,
                direction * (a * p + m0),
                breakaway,
                sliding,
                stribeck,
                viscous,
                direction * p,
            )
            if s > 0.0:
                return (
                    direction * s,
                    False,
                    direction * friction_law(s, breakaway, sliding, stribeck, viscous),
                )
        else:
            f = sliding * direction
            p_new = (a * p + m0 - f) / (a - m1 + viscous)
            if p_new * direction > 0.0:
                if viscous != 0.0:
                    f = direction * (sliding + viscous * direction * p_new)
                return p_new, False, f
        p, stuck = 0.0, True  # stopped within the step: test breakaway from rest
    return 0.0, True, m0


@njit(cache=True)
def _advance_roll(st, p_new, stuck, f, dt):  # type: ignore[no-untyped-def]
    """Roll rate, stick flag, friction and roll angle (trapezoidal) after one step."""
    st[STUCK] = 1.0 if stuck else 0.0
    st[M_FRIC] = f
    st[P_DOT] = (p_new - st[P]) / dt
    st[PHI] += 0.5 * (st[P] + p_new) * dt
    st[P] = p_new


@njit(cache=True)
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
        # friction moments in force at this airspeed (load factor 0: times exactly 1.0)
        load = 1.0 + par[LOAD_Q] * u * u
        breakaway, sliding = par[M_BREAK] * load, par[M_SLIDE] * load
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
                    st[P],
                    st[STUCK] > 0.5,
                    m0,
                    m1,
                    par[I_ROLL],
                    dt,
                    breakaway,
                    sliding,
                    par[P_STRIBECK],
                    par[C_VISCOUS],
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
                st[P],
                st[STUCK] > 0.5,
                0.0,
                0.0,
                par[I_ROLL],
                dt,
                breakaway,
                sliding,
                par[P_STRIBECK],
                par[C_VISCOUS],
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
