"""Compiled (numba) inner loops of the unsteady aeroelastic steppers: one implementation, used by
the Python steppers of :mod:`rollwing_ros.aeroelastic.stepping` and :mod:`rollwing_ros.aeroelastic.rom`
and by the rig's time loop, so that a step costs microseconds instead of the ~15 us of numpy calls.

Two model forms:
  * full order (Eq. 16), state s = [h; Q_s g; D1.g; C1.g]: projections
    y = P_state s + P_te eta_te + P_le eta_le + P_alpha alpha' + P_p p_bar', convection by an index map;
  * dense LTI (the ROM of Eq. 17 in real form), x' = F x + F_u theta', moments = M_x x + M_u theta',
    theta = (alpha, p_bar, eta_te, eta_le). The ROM's F is modal (:func:`modal_commit`): each
    mode's real and imaginary parts turn by its eigenvalue, driven by the change of theta; the
    step costs O(n) instead of the O(n^2) of a dense product (:func:`lti_commit`, kept general).
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: A state entry below this is zero (fo_commit, modal_commit): far below any circulation the
#: model resolves, and above the subnormal numbers whose arithmetic is many times slower.
TINY = 1e-200


@njit(cache=True, fastmath=True)
def fo_predict(s, p_state, p_te, p_le, eta_te, eta_le, y0):  # type: ignore[no-untyped-def]
    """y0 = P_state s + P_te eta_te + P_le eta_le; returns (torsion, roll) at alpha' = p' = 0."""
    n_rows, n = p_state.shape
    for i in range(n_rows):
        acc = p_te[i] * eta_te + p_le[i] * eta_le
        for j in range(n):
            acc += p_state[i, j] * s[j]
        y0[i] = acc
    return y0[0] + s[n - 2], y0[1] + s[n - 1]


@njit(cache=True)
def fo_commit(s, y0, p_alpha, p_p, alpha, p_bar, src, last, first, relaxation, u):  # type: ignore[no-untyped-def]
    """Advance the full-order state with the chosen alpha', p_bar' (after fo_predict)."""
    nk = src.shape[0]
    kn = first.shape[0]
    for i in range(nk):
        u[i] = s[src[i]]
    for i in range(last.shape[0]):
        u[last[i]] += relaxation * s[last[i]]
    for n in range(kn):
        strip = y0[4 + n] + p_alpha[4 + n] * alpha + p_p[4 + n] * p_bar
        u[first[n]] -= strip
        s[nk + n] = strip
    for i in range(nk):
        # (a wake that decays at a steady state reaches subnormal numbers, about three times
        # slower to step; parts below TINY are zero, as in modal_commit)
        s[i] = u[i] if abs(u[i]) > TINY else 0.0
    m = s.shape[0]
    s[m - 2] = y0[2] + p_alpha[2] * alpha + p_p[2] * p_bar
    s[m - 1] = y0[3] + p_alpha[3] * alpha + p_p[3] * p_bar


@njit(cache=True, fastmath=True)
def lti_predict(x, m_x, m_u, eta_te, eta_le):  # type: ignore[no-untyped-def]
    """Moments (torsion, roll) of the dense LTI form at alpha' = p' = 0."""
    out0 = m_u[0, 2] * eta_te + m_u[0, 3] * eta_le
    out1 = m_u[1, 2] * eta_te + m_u[1, 3] * eta_le
    for j in range(x.shape[0]):
        out0 += m_x[0, j] * x[j]
        out1 += m_x[1, j] * x[j]
    return out0, out1


@njit(cache=True, fastmath=True)
def lti_commit(x, f, f_u, theta, buf):  # type: ignore[no-untyped-def]
    """x' = F x + F_u theta' in place."""
    n = x.shape[0]
    for i in range(n):
        acc = 0.0
        for k in range(4):
            acc += f_u[i, k] * theta[k]
        for j in range(n):
            acc += f[i, j] * x[j]
        buf[i] = acc
    for i in range(n):
        x[i] = buf[i]


@njit(cache=True, fastmath=True)
def modal_commit(x, z, w, theta, buf):  # type: ignore[no-untyped-def]
    """x' = F x + F_u theta' for the ROM's modal F (rollwing_ros.aeroelastic.rom), in O(n).

    x = [Re gamma; Im gamma; theta] with r modes; ``z`` (r, 2) holds each mode's eigenvalue
    (Re, Im), ``w`` (2 r + 4, 4) is F_u = [Re W; Im W; I]. Then gamma' = z gamma + W (theta' -
    theta) (Eq. 17's first row) and the last four entries become theta'.

    A mode decaying at a steady state would reach subnormal numbers, whose arithmetic is about a
    hundred times slower: parts below TINY (far below any circulation the model resolves) are
    set to zero.
    """
    r = z.shape[0]
    for i in range(r):
        acc_re = z[i, 0] * x[i] - z[i, 1] * x[r + i]
        acc_im = z[i, 1] * x[i] + z[i, 0] * x[r + i]
        for k in range(4):
            d = theta[k] - x[2 * r + k]
            acc_re += w[i, k] * d
            acc_im += w[r + i, k] * d
        buf[i] = acc_re if abs(acc_re) > TINY else 0.0
        buf[r + i] = acc_im if abs(acc_im) > TINY else 0.0
    for i in range(2 * r):
        x[i] = buf[i]
    for k in range(4):
        x[2 * r + k] = theta[k]


def as_float_arrays(*arrays: np.ndarray) -> tuple[np.ndarray, ...]:
    """Contiguous float64 copies for the kernels."""
    return tuple(np.ascontiguousarray(a, dtype=np.float64) for a in arrays)
