"""Reduced-order aerodynamic model with static correction (Eqs. 17, 18).

The free aerodynamic system A Gamma^{t+1} + B Gamma^t = 0 has eigenvalues z (Gamma^{t+1} = z Gamma^t)
with right eigenvectors X and left eigenvectors Y, normalised so that Y^T A X = I (then
Y^T B X = -Z). The circulation is split into its quasi-static part and a modal remainder,

    Gamma = X_Ra gamma + (A + B)^{-1} E theta,     E = [T_alpha, -T_p, T_t, T_l],

where theta = (alpha, p c/U, eta_te, eta_le). Substituting into Eq. 9 and projecting with Y gives
the first row of Eq. 17,

    gamma^{t+1} = Z_Ra gamma^t + Y_Ra^T B (A + B)^{-1} E (theta^{t+1} - theta^t)

(Y^T [I - A (A+B)^{-1}] = Y^T B (A+B)^{-1}); the moment rows G2 Gamma^{t+1} + G1 Gamma^t follow.
The paper keeps the surface rotations quasi-static and constant; here they are columns of E like
alpha and p, which reduces to Eq. 17 when they are constant and stays right when they change.
Modes are retained from the least damped (largest |z|, i.e. largest Re(ln z)/dt) down; a complex
pair is always kept whole. Because the static part is exact, the steady state is exact for any R_a.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from rollwing_ros.aero import loads
from rollwing_ros.aero.uvlm import VortexLattice
from rollwing_ros.aeroelastic.kernels import as_float_arrays, lti_predict, modal_commit
from rollwing_ros.aeroelastic.stepping import AeroStepper

FloatArray = NDArray[np.floating[Any]]
ComplexArray = NDArray[np.complexfloating[Any, Any]]


@dataclass(frozen=True)
class ModalBasis:
    """Eigen-decomposition of the free aerodynamic system, sorted least damped first.

    Attributes:
        z: discrete-time eigenvalues. x: right eigenvectors (columns). yt_b: rows Y^T B.
        static: (A + B)^{-1} E, shape (N, 4). n_wing: wing unknowns (to pad load vectors).
    """

    z: ComplexArray
    x: ComplexArray
    yt_b: ComplexArray
    static: FloatArray
    n_wing: int

    @classmethod
    def cached(cls, model: VortexLattice, cache_dir: Path | None = None) -> ModalBasis:
        """The basis of ``model``, from a cache file keyed by the lattice's operators if present.

        The eigen-decomposition takes seconds; the cache (default ~/.cache/rollwing_ros, or
        $ROLLWING_CACHE) makes a node start in well under a second after the first run.
        """
        root = cache_dir or Path(
            os.environ.get("ROLLWING_CACHE", Path.home() / ".cache" / "rollwing_ros")
        )
        a, b, e = model.system_matrices()
        key = hashlib.sha256(
            b"".join(np.ascontiguousarray(m).tobytes() for m in (a, b, e))
        ).hexdigest()[:24]
        path = root / f"modal_basis_{key}.npz"
        if path.exists():
            try:
                with np.load(path) as f:
                    return cls(f["z"], f["x"], f["yt_b"], f["static"], int(f["n_wing"]))
            except (OSError, KeyError, ValueError):
                path.unlink(missing_ok=True)
        basis = cls.compute(model)
        try:
            root.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(f".{os.getpid()}.tmp.npz")
            np.savez(
                tmp, z=basis.z, x=basis.x, yt_b=basis.yt_b, static=basis.static, n_wing=basis.n_wing
            )
            tmp.replace(path)
        except OSError:
            pass  # a read-only home: compute every time
        return basis

    @classmethod
    def compute(cls, model: VortexLattice) -> ModalBasis:
        """Eigen-decompose -A^{-1} B (a dense eigenproblem of all N unknowns: about 1.5 s at N = 1200)."""
        a, b, e = model.system_matrices()
        phi = -np.linalg.solve(a, b)
        z, vl, vr = sla.eig(phi, left=True, right=True, check_finite=False)
        order = np.argsort(-np.abs(z), kind="stable")
        z, vl, vr = z[order], vl[:, order], vr[:, order]
        # Left eigenvectors w of phi: w^H phi = z w^H. Y^T = w^H A^{-1} / (w^H x) gives Y^T A X = I,
        # and Y^T B = -(z / (w^H x)) w^H.
        norm = np.einsum("ij,ij->j", vl.conj(), vr)
        yt_b = -(z / norm)[:, None] * vl.conj().T
        static = np.linalg.solve(a + b, e)
        return cls(z, vr, yt_b, static, model.lattice.n_wing)

    def retained(self, n_modes: int) -> int:
        """n_modes, raised by one where it would split a complex-conjugate pair."""
        n = int(min(max(n_modes, 0), self.z.size))
        splits_pair = (
            0 < n < self.z.size
            and abs(self.z[n - 1].imag) > 1e-12
            and np.isclose(self.z[n], np.conj(self.z[n - 1]), rtol=1e-9, atol=1e-12)
        )
        if splits_pair:
            n += 1
        return n


class ReducedOrderStepper(AeroStepper):
    """The aeroelastic stepper of Eq. 17 with R_a modes (the interface of AeroStepper).

    In real form the state is x = [Re gamma; Im gamma; theta] and one step is
    x' = F x + F_u theta' with moments M_x x + M_u theta' (G2 acting on Gamma^{t+1}, G1 on Gamma^t).
    """

    def __init__(
        self,
        model: VortexLattice,
        elastic_axis: float,
        n_modes: int,
        basis: ModalBasis | None = None,
    ):
        self.basis = basis if basis is not None else ModalBasis.cached(model)
        b = self.basis
        self.n_modes = b.retained(n_modes)
        r = self.n_modes
        lat = model.lattice
        pad = np.zeros(lat.kn * lat.n_wake)
        d2, d1 = (np.concatenate([v, pad]) for v in loads.moment_vectors(lat, elastic_axis))
        c2, c1 = (np.concatenate([v, pad]) for v in loads.roll_vectors(lat))
        g2 = np.vstack([d2, c2])  # rows acting on Gamma^{t+1}
        g1 = np.vstack([d1, c1])  # rows acting on Gamma^t
        x = b.x[:, :r]
        z = b.z[:r]
        w = b.yt_b[:r] @ b.static  # (r, 4): Y^T B (A+B)^{-1} E
        n = 2 * r + 4
        f = np.zeros((n, n))
        f[:r, :r], f[:r, r : 2 * r], f[:r, 2 * r :] = np.diag(z.real), -np.diag(z.imag), -w.real
        f[r : 2 * r, :r], f[r : 2 * r, r : 2 * r], f[r : 2 * r, 2 * r :] = (
            np.diag(z.imag),
            np.diag(z.real),
            -w.imag,
        )
        f_u = np.vstack([w.real, w.imag, np.eye(4)])
        c_new = np.hstack([(g2 @ x).real, -(g2 @ x).imag, g2 @ b.static])
        c_old = np.hstack([(g1 @ x).real, -(g1 @ x).imag, g1 @ b.static])
        self._f, self._f_u = as_float_arrays(f, f_u)
        # what the modal step needs of F: each mode's eigenvalue (modal_commit)
        (self._z,) = as_float_arrays(np.column_stack([z.real, z.imag]))
        self._m_x, self._m_u = as_float_arrays(c_new @ f + c_old, c_new @ f_u)
        mu = self._m_u
        self._affine = (float(mu[0, 0]), float(mu[0, 1]), float(mu[1, 0]), float(mu[1, 1]))
        self.reset()

    def _clear(self) -> None:
        self.x: FloatArray = np.zeros(2 * self.n_modes + 4)
        self._buf: FloatArray = np.zeros_like(self.x)
        self._theta: FloatArray = np.zeros(4)

    def _predict_rest(self, eta_te: float, eta_le: float) -> tuple[float, float]:
        t0, r0 = lti_predict(self.x, self._m_x, self._m_u, eta_te, eta_le)
        self._theta[2], self._theta[3] = eta_te, eta_le
        return t0, r0

    def _advance(self, alpha: float, p_bar: float) -> None:
        self._theta[0], self._theta[1] = alpha, p_bar
        modal_commit(self.x, self._z, self._f_u, self._theta, self._buf)

    def rescale(self, factor: float) -> None:
        # Gamma = X gamma + S theta: scaling both parts scales the represented circulation.
        self.x *= factor

    def kernel_arrays(self) -> tuple[Any, ...]:
        """(x, M_x, M_u, z, F_u, theta, buf): see rollwing_ros.aeroelastic.kernels.lti_predict and
        modal_commit (shared, not copied)."""
        return (self.x, self._m_x, self._m_u, self._z, self._f_u, self._theta, self._buf)

    @staticmethod
    def placeholder_kernel_arrays() -> tuple[Any, ...]:
        """Smallest arrays of kernel_arrays' layout, dtypes and dimensions (so the compiled loop
        keeps one signature), for a rig that runs the other model form."""
        return (
            np.zeros(1),
            np.zeros((2, 1)),
            np.zeros((2, 4)),
            np.zeros((1, 2)),
            np.zeros((1, 4)),
            np.zeros(4),
            np.zeros(1),
        )
