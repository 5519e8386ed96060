r"""Static Kirchhoff rods (general section, natural curvature, dead/follower tip loads) by shooting.

Model and conventions
---------------------
Arc length :math:`s \in [0, L]` of the reference configuration. The section frame is
:math:`\Lambda(s) = [e_1\ e_2\ e_3] \in SO(3)` with :math:`e_3` the tangent direction and
:math:`e_1, e_2` the principal axes of the section (columns of the matrix). The rod is
unshearable and extensible: :math:`r' = (1 + \varepsilon)\,e_3`. The convected curvature
:math:`K = \operatorname{axial}(\Lambda^T\Lambda')` (so :math:`\Lambda' = \Lambda\hat K`) holds the
bending curvatures :math:`K_1, K_2` about :math:`e_1, e_2` and the twist rate :math:`K_3`. The
stored energy per unit reference length is

.. math::

    W = \tfrac12 EI_1 (K_1 - K^0_1)^2 + \tfrac12 EI_2 (K_2 - K^0_2)^2
        + \tfrac12 GJ (K_3 - K^0_3)^2 + \tfrac12 EA\,\varepsilon^2

with a constant natural curvature :math:`K^0` in the section frame, so the unloaded rod is
:math:`\Lambda(s) = \Lambda_0 \exp(s\hat K^0)` (straight, pre-twisted, circular arc, helix). The
contact force :math:`n` and moment :math:`m` are spatial; constitutive laws
:math:`\Lambda^T m = C (K - K^0)`, :math:`C = \operatorname{diag}(EI_1, EI_2, GJ)`, and
:math:`\varepsilon = n\cdot e_3/EA` (:math:`EA = \infty` is the inextensible rod). Equilibrium
without distributed loads: :math:`n' = 0`, :math:`m' + r'\times n = 0`.

Example frames: a rod along the global :math:`E_1` with the benchmark's (tangent, d2, d3) =
(:math:`E_1, E_2, E_3`) has :math:`\Lambda_0 = [E_2\ E_3\ E_1]`; a circular arc starting along
:math:`E_1` and curving towards :math:`+E_2` in the :math:`E_1E_2` plane has that
:math:`\Lambda_0` and :math:`K^0 = (0, 1/R, 0)` (:math:`e_3' = K^0_2\,e_1 - K^0_1\,e_2`).

Bathe-Bolourchi 45-degree bend: :func:`bathe_bolourchi_bend` (its values and their accuracy:
docs/NOTES.md). Finite element tests call the function rather than copy numbers.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import solve_ivp
from scipy.optimize import OptimizeResult, brentq
from scipy.spatial.transform import Rotation

from fenics_rods.errors import ConvergenceError

__all__ = [
    "KirchhoffSection",
    "KirchhoffShot",
    "KirchhoffSolution",
    "bathe_bolourchi_bend",
    "greenhill_clamped_critical_moment",
    "greenhill_pinned_critical_moment",
    "kirchhoff_rod",
    "kirchhoff_shot",
    "rectangle_torsion_constant_series",
]

_RTOL = 1e-13
_ATOL = 1e-13
_NEWTON_TOL = 1e-12
_MAX_NEWTON = 15
_MAX_CUTS = 12
_N_GRID = 1001
# Offsets of (r, q, m) in the base state; the tangent columns (dr, dtheta, dm, dn) follow.
_NB = 10
_NT = 12


# --------------------------------------------------------------------------- data classes


@dataclass(frozen=True)
class KirchhoffSection:
    r"""Stiffnesses of a Kirchhoff rod section in its principal axes :math:`e_1, e_2`.

    Attributes:
        EA: axial stiffness (``math.inf`` for an inextensible rod).
        EI1: bending stiffness about :math:`e_1` (multiplies :math:`(K_1 - K^0_1)`).
        EI2: bending stiffness about :math:`e_2`.
        GJ: torsional stiffness (multiplies the twist rate :math:`K_3 - K^0_3`).
    """

    EA: float
    EI1: float
    EI2: float
    GJ: float

    def __post_init__(self) -> None:
        for name in ("EI1", "EI2", "GJ"):
            value = float(getattr(self, name))
            if not (value > 0.0 and math.isfinite(value)):
                raise ValueError(f"{name} must be finite and > 0, got {value!r}")
        if not float(self.EA) > 0.0:
            raise ValueError(f"EA must be > 0 (math.inf allowed), got {self.EA!r}")

    @property
    def bending_torsion(self) -> np.ndarray:
        r""":math:`C = (EI_1, EI_2, GJ)` as an array of shape ``(3,)``."""
        return np.array([self.EI1, self.EI2, self.GJ], dtype=float)


@dataclass(frozen=True, eq=False)
class KirchhoffSolution:
    r"""Converged static Kirchhoff rod: fine-grid fields, tip values and dense output.

    Attributes:
        s: reference arc lengths of the grid, shape ``(n,)``, from 0 to :math:`L`.
        r: centreline positions :math:`r(s)`, shape ``(n, 3)``.
        frames: section frames :math:`\Lambda(s) = [e_1\ e_2\ e_3]`, shape ``(n, 3, 3)``
            (``frames[i][:, 2]`` is the tangent direction).
        n: the (constant) spatial contact force, shape ``(3,)``; equals the tip force.
        m: spatial contact moments :math:`m(s)`, shape ``(n, 3)``.
        curvature: convected curvature :math:`K(s)`, shape ``(n, 3)``.
        tip_position: :math:`r(L)` from the end of the integration, shape ``(3,)``.
        tip_frame: :math:`\Lambda(L)`, shape ``(3, 3)``.
        m0: the converged root moment :math:`m(0)`, shape ``(3,)``.
        residual: norm of the end-condition residual of the converged shot (moment units).
        length: rod length :math:`L`.
        newton_iterations: Newton iterations summed over all load steps.
        reference_tip: tip position :math:`r(L)` of the unloaded rod (natural shape).
    """

    s: np.ndarray
    r: np.ndarray
    frames: np.ndarray
    n: np.ndarray
    m: np.ndarray
    curvature: np.ndarray
    tip_position: np.ndarray
    tip_frame: np.ndarray
    m0: np.ndarray
    residual: float
    length: float
    newton_iterations: int = 0
    reference_tip: np.ndarray = field(default_factory=lambda: np.zeros(3))
    _dense: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]] | None = field(
        default=None, repr=False
    )

    @property
    def tip_displacement(self) -> np.ndarray:
        """Tip displacement :math:`r(L) - r^{\\mathrm{ref}}(L)` from the unloaded shape."""
        return self.tip_position - self.reference_tip

    def _evaluate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s = np.atleast_1d(np.asarray(s, dtype=float))
        if np.any(s < -1e-14 * self.length) or np.any(s > self.length * (1.0 + 1e-14)):
            raise ValueError("s must lie in [0, L]")
        if self._dense is None:
            raise ValueError("this solution has no dense output")
        return self._dense(s)

    def position(self, s: np.ndarray) -> np.ndarray:
        """Centreline :math:`r(s)` from the DOP853 dense output, shape ``(n, 3)``.

        Args:
            s: arc lengths in :math:`[0, L]`, shape ``(n,)`` (a scalar is accepted).
        """
        return self._evaluate(s)[0]

    def frame(self, s: np.ndarray) -> np.ndarray:
        r"""Section frames :math:`\Lambda(s)` from the dense output, shape ``(n, 3, 3)``."""
        return self._evaluate(s)[1]

    def moment(self, s: np.ndarray) -> np.ndarray:
        """Spatial contact moments :math:`m(s)` from the dense output, shape ``(n, 3)``."""
        return self._evaluate(s)[2]


@dataclass(frozen=True, eq=False)
class KirchhoffShot:
    r"""One shot from :math:`s = 0` with given :math:`m(0)` and force :math:`n`.

    Attributes:
        tip_position: :math:`r(L)`, shape ``(3,)``.
        tip_frame: :math:`\Lambda(L)`, shape ``(3, 3)``.
        tip_moment: :math:`m(L)`, shape ``(3,)``.
        jacobian: shape ``(9, 9)``; rows :math:`(\delta r(L), \delta\varphi(L), \delta m(L))`
            with :math:`\delta\varphi` the *spatial* rotation vector of a frame
            (:math:`\delta\Lambda = \hat{\delta\varphi}\,\Lambda`), columns
            :math:`(\delta m(0), \delta n, \delta\varphi(0))`. From the variational
            equations, integrated with the state (exact derivative of the shot to the
            integration tolerance).
    """

    tip_position: np.ndarray
    tip_frame: np.ndarray
    tip_moment: np.ndarray
    jacobian: np.ndarray


# --------------------------------------------------------------------------- kinematics


def _quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices of quaternions ``(w, x, y, z)``, shape ``(4, ...)`` -> ``(..., 3, 3)``.

    The quaternions are normalised here, so the matrices are orthogonal to round-off.
    """
    q = q / np.linalg.norm(q, axis=0)
    w, x, y, z = q
    return np.moveaxis(
        np.array(
            [
                [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
                [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
                [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
            ]
        ),
        (0, 1),
        (-2, -1),
    )


def _quat_to_matrix_1(w: float, x: float, y: float, z: float) -> np.ndarray:
    """Rotation matrix of one quaternion (normalised here); the scalar path of the ODE."""
    s = 2.0 / (w * w + x * x + y * y + z * z)
    return np.array(
        [
            [1.0 - s * (y * y + z * z), s * (x * y - w * z), s * (x * z + w * y)],
            [s * (x * y + w * z), 1.0 - s * (x * x + z * z), s * (y * z - w * x)],
            [s * (x * z - w * y), s * (y * z + w * x), 1.0 - s * (x * x + y * y)],
        ]
    )


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product along the last axis (cheaper than ``np.cross`` for tiny arrays)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def _hat(v: np.ndarray) -> np.ndarray:
    """Skew matrix of a 3-vector: ``_hat(a) @ b == cross(a, b)``."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _check_rotation(Lambda0: np.ndarray) -> np.ndarray:
    lam = np.asarray(Lambda0, dtype=float).reshape(3, 3)
    if np.abs(lam.T @ lam - np.eye(3)).max() > 1e-12 or np.linalg.det(lam) < 0.0:
        raise ValueError("Lambda0 must be a rotation matrix (orthonormal to 1e-12, det = +1)")
    return lam


def _vector(name: str, value: np.ndarray | tuple[float, float, float] | None) -> np.ndarray:
    v = np.zeros(3) if value is None else np.asarray(value, dtype=float).reshape(3)
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be finite, got {v!r}")
    return v


# --------------------------------------------------------------------------- the ODE


class _Rod:
    r"""Nondimensional shooting problem: :math:`\tilde s = s/L`, :math:`\tilde r = (r - r_0)/L`,
    :math:`\tilde m = m L/C_{\max}`, :math:`\tilde n = n L^2/C_{\max}`.

    Every state is then of order one and a single ``rtol``/``atol`` pair is meaningful for
    positions, quaternion and moments alike, whatever the units of the problem.
    """

    @classmethod
    def checked(
        cls,
        section: KirchhoffSection,
        length: float,
        K0: ArrayLike,
        r0: ArrayLike,
        Lambda0: ArrayLike | None,
        rtol: float,
        atol: float,
    ) -> _Rod:
        """The problem from user input: vectors checked, Lambda0 = I by default."""
        return cls(
            section,
            length,
            _vector("K0", K0),
            _vector("r0", r0),
            _check_rotation(np.eye(3) if Lambda0 is None else Lambda0),
            float(rtol),
            float(atol),
        )

    def __init__(
        self,
        section: KirchhoffSection,
        length: float,
        K0: np.ndarray,
        r0: np.ndarray,
        Lambda0: np.ndarray,
        rtol: float,
        atol: float,
    ) -> None:
        if not (length > 0.0 and math.isfinite(length)):
            raise ValueError(f"length must be finite and > 0, got {length!r}")
        c = section.bending_torsion
        self.L = float(length)
        self.cmax = float(c.max())
        self.moment_scale = self.cmax / self.L
        self.force_scale = self.cmax / self.L**2
        self.D = self.cmax / c  # L C^{-1} (Lambda^T m) in the scaled variables
        self.k0 = self.L * K0
        # eps = n.e3 / EA = (force_scale / EA) * (n~ . e3); 0 for EA = inf.
        self.inv_ea = self.force_scale / float(section.EA)
        self.r0 = r0
        self.Lambda0 = Lambda0
        x, y, z, w = Rotation.from_matrix(Lambda0).as_quat()
        self.q0 = np.array([w, x, y, z])
        self.rtol = rtol
        self.atol = atol

    def rhs(self, f: np.ndarray, ncols: int) -> Callable[[float, np.ndarray], np.ndarray]:
        r"""Right-hand side of the state and of ``ncols`` tangent columns.

        Base state :math:`(\tilde r, q, \tilde m)`:

        .. math::

            K = D\,\Lambda^T\tilde m + \tilde K^0, \quad
            \tilde r' = (1+\varepsilon)e_3, \quad q' = \tfrac12\,q\otimes(0, K), \quad
            \tilde m' = -\tilde r'\times\tilde n.

        The quaternion product keeps :math:`|q|` constant exactly; :math:`\Lambda` is built
        from :math:`q/|q|` so it is orthogonal to round-off whatever the drift. Tangent columns
        :math:`(\delta r, \delta\theta, \delta m, \delta n)` with the *material* rotation
        perturbation :math:`\delta\Lambda = \Lambda\hat{\delta\theta}`: varying
        :math:`\Lambda' = \Lambda\hat K` gives
        :math:`\delta\theta' = \delta K - K\times\delta\theta`, and

        .. math::

            \delta K = D(\Lambda^T\delta m - \delta\theta\times\Lambda^T m), \quad
            \delta e_3 = \Lambda(\delta\theta\times E_3), \quad
            \delta\varepsilon = (\delta n\cdot e_3 + n\cdot\delta e_3)/EA,

            \delta r' = \delta\varepsilon\,e_3 + (1+\varepsilon)\,\delta e_3, \quad
            \delta m' = -\delta r'\times n - r'\times\delta n, \quad \delta n' = 0.
        """
        D, k0, inv_ea = self.D, self.k0, self.inv_ea
        f = np.asarray(f, dtype=float)
        f0, f1, f2 = (float(v) for v in f)
        hat_f = _hat(f)
        # The tangent equations are linear, T' = T A^T with the 12 x 12 matrix A(s) acting on
        # (dr, dtheta, dm, dn); only its nonzero blocks are refreshed at each evaluation.
        A = np.zeros((_NT, _NT))

        def fun(_s: float, y: np.ndarray) -> np.ndarray:
            qw, qx, qy, qz = y[3], y[4], y[5], y[6]
            lam = _quat_to_matrix_1(qw, qx, qy, qz)
            m = y[7:10]
            mc = m @ lam  # Lambda^T m
            K = D * mc + k0
            e1, e2, e3 = lam[:, 0], lam[:, 1], lam[:, 2]
            eps = inv_ea * (f0 * e3[0] + f1 * e3[1] + f2 * e3[2])
            dr = (1.0 + eps) * e3
            k1, k2, k3 = K
            out = np.empty_like(y)
            out[0:3] = dr
            # q' = q (x) (0, K) / 2
            out[3] = -0.5 * (qx * k1 + qy * k2 + qz * k3)
            out[4] = 0.5 * (qw * k1 + qy * k3 - qz * k2)
            out[5] = 0.5 * (qw * k2 + qz * k1 - qx * k3)
            out[6] = 0.5 * (qw * k3 + qx * k2 - qy * k1)
            out[7] = -(dr[1] * f2 - dr[2] * f1)
            out[8] = -(dr[2] * f0 - dr[0] * f2)
            out[9] = -(dr[0] * f1 - dr[1] * f0)
            if ncols:
                # de3 = Lambda (dtheta x E3) = G dtheta, G = [-e2, e1, 0]
                G = np.zeros((3, 3))
                G[:, 0] = -e2
                G[:, 1] = e1
                a_rth = inv_ea * np.outer(e3, f @ G) + (1.0 + eps) * G
                a_rn = inv_ea * np.outer(e3, e3)
                A[0:3, 3:6] = a_rth
                A[0:3, 9:12] = a_rn
                # dK = D (Lambda^T dm + mc x dtheta); dtheta' = dK - K x dtheta
                A[3:6, 3:6] = D[:, None] * _hat(mc) - _hat(K)
                A[3:6, 6:9] = D[:, None] * lam.T
                # dm' = f x dr' - r' x dn
                A[6:9, 3:6] = hat_f @ a_rth
                A[6:9, 9:12] = hat_f @ a_rn - _hat(dr)
                out[_NB:] = (y[_NB:].reshape(ncols, _NT) @ A.T).ravel()
            return out

        return fun

    def integrate(
        self, m0: np.ndarray, f: np.ndarray, tangents: np.ndarray | None, *, dense: bool = False
    ) -> OptimizeResult:
        """Integrate from s~ = 0 to 1; ``tangents`` are the initial columns, shape (k, 12)."""
        ncols = 0 if tangents is None else tangents.shape[0]
        y0 = np.concatenate([np.zeros(3), self.q0, m0])
        if ncols:
            y0 = np.concatenate([y0, tangents.ravel()])
        return solve_ivp(
            self.rhs(f, ncols),
            (0.0, 1.0),
            y0,
            method="DOP853",
            rtol=self.rtol,
            atol=self.atol,
            dense_output=dense,
        )

    def to_dimensional(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Positions ``(n, 3)``, frames ``(n, 3, 3)``, moments ``(n, 3)`` of states ``(10, n)``."""
        r = self.r0 + self.L * y[0:3].T
        frames = _quat_to_matrix(y[3:7])
        return r, frames, self.moment_scale * y[7:10].T


# --------------------------------------------------------------------------- public solvers


def kirchhoff_shot(
    section: KirchhoffSection,
    length: float,
    m0: np.ndarray,
    F: np.ndarray,
    *,
    K0: np.ndarray | None = None,
    r0: np.ndarray | None = None,
    Lambda0: np.ndarray | None = None,
    rtol: float = _RTOL,
    atol: float = _ATOL,
) -> KirchhoffShot:
    r"""Integrate the rod once from the clamped end with a given root moment and force.

    Solves the initial value problem :math:`r(0) = r_0`, :math:`\Lambda(0) = \Lambda_0`,
    :math:`m(0) = m_0`, :math:`n \equiv F` of the model in the module docstring and its
    variational equations (see :meth:`_Rod.rhs`), so the tip state comes with its exact
    derivative with respect to :math:`(m_0, F)` and the rotation of :math:`\Lambda_0`. Used by
    :func:`kirchhoff_rod` (columns :math:`\delta m_0`) and for linearised stability problems
    with other end conditions (e.g. the Greenhill problems, where :math:`F` is a reaction).

    Args:
        section: the section stiffnesses.
        length: rod length :math:`L`.
        m0: spatial moment :math:`m(0)`, shape ``(3,)``.
        F: spatial contact force (constant along the rod), shape ``(3,)``.
        K0: natural curvature in the section frame (default 0).
        r0: position of the clamped end (default the origin).
        Lambda0: frame of the clamped end (default the identity).
        rtol: DOP853 relative tolerance (on the nondimensional states).
        atol: DOP853 absolute tolerance (on the nondimensional states).

    Returns:
        The tip state and the :math:`9\times9` Jacobian (:class:`KirchhoffShot`).
    """
    rod = _Rod.checked(section, length, K0, r0, Lambda0, rtol, atol)
    f = _vector("F", F) / rod.force_scale
    cols = np.zeros((9, _NT))
    cols[0:3, 6:9] = np.eye(3)
    cols[3:6, 9:12] = np.eye(3)
    cols[6:9, 3:6] = rod.Lambda0  # row k: delta theta(0) = Lambda0^T E_k
    sol = rod.integrate(_vector("m0", m0) / rod.moment_scale, f, cols)
    if not sol.success:
        raise ConvergenceError(f"Kirchhoff shot: integration failed: {sol.message}")
    y = sol.y[:, -1]
    r, frames, m = rod.to_dimensional(y[:_NB, None])
    lam = frames[0]
    t = y[_NB:].reshape(9, _NT)
    jac = np.empty((9, 9))
    jac[0:3] = rod.L * t[:, 0:3].T
    jac[3:6] = lam @ t[:, 3:6].T  # spatial rotation vector: delta phi = Lambda delta theta
    jac[6:9] = rod.moment_scale * t[:, 6:9].T
    # Back to dimensional columns: delta m0 = moment_scale delta m~0, delta n = force_scale dn~.
    jac[:, 0:3] /= rod.moment_scale
    jac[:, 3:6] /= rod.force_scale
    return KirchhoffShot(tip_position=r[0], tip_frame=lam, tip_moment=m[0], jacobian=jac)


def kirchhoff_rod(
    section: KirchhoffSection,
    length: float,
    *,
    K0: np.ndarray | None = None,
    r0: np.ndarray | None = None,
    Lambda0: np.ndarray | None = None,
    F: np.ndarray | None = None,
    M: np.ndarray | None = None,
    follower: bool = False,
    steps: int = 1,
    rtol: float = _RTOL,
    atol: float = _ATOL,
    tol: float = _NEWTON_TOL,
    n_grid: int = _N_GRID,
) -> KirchhoffSolution:
    r"""Static Kirchhoff rod clamped at :math:`s = 0`, loaded at :math:`s = L`, by shooting.

    Boundary conditions: :math:`r(0) = r_0`, :math:`\Lambda(0) = \Lambda_0`; at :math:`s = L`
    the dead force :math:`n(L) = F` and either the dead moment :math:`m(L) = M`
    (``follower=False``) or the follower moment :math:`m(L) = \Lambda(L) M` with :math:`M`
    given in the section frame (``follower=True``). With no distributed load
    :math:`n \equiv F`, so the only unknown is :math:`m_0 = m(0)`. The shot of
    :func:`kirchhoff_shot` (DOP853 on the nondimensional states) is corrected by Newton on
    the end residual

    .. math::

        R(m_0) = m(L) - M \quad\text{(dead)}, \qquad
        R(m_0) = \Lambda(L)^T m(L) - M \quad\text{(follower)},

    whose Jacobian comes from the variational equations (quadratic convergence). A Newton
    step is shortened to :math:`|\Delta\tilde m_0| \le 1 + |\tilde m_0|/2` (a trust region:
    :math:`\Delta\tilde m_0 = 1` turns the tip by about a radian, longer steps jump between
    equilibria) and halved until :math:`|R|` decreases. Loads are ramped,
    :math:`(F, M) \to \lambda(F, M)` with :math:`\lambda = 1/\text{steps}, \dots, 1`; each
    step starts from the Euler predictor
    :math:`\Delta m_0 = -J^{-1}(R + \partial_\lambda R\,\Delta\lambda)` of the previous
    converged shot (:math:`\partial_\lambda R` from a tangent column :math:`\delta n = F`),
    and a step whose Newton iteration fails (15 iterations) is bisected, up to 12 times in a
    row. A continuation in the load follows one equilibrium branch from the unloaded rod; it
    cannot pass a limit point, and dead and follower moments may end on different branches
    for the same end moment. Convergence:
    :math:`|R| \le \text{tol}\cdot\max(1, |\tilde M|, |\tilde F|)` in units of
    :math:`C_{\max}/L` (:math:`\tilde F = F L^2/C_{\max}`, :math:`\tilde M = ML/C_{\max}`).

    Args:
        section: the section stiffnesses.
        length: rod length :math:`L`.
        K0: natural curvature :math:`K^0` in the section frame (default 0).
        r0: position of the clamped end (default the origin).
        Lambda0: frame :math:`[e_1\ e_2\ e_3]` of the clamped end (default the identity).
        F: dead tip force, spatial (default 0).
        M: tip moment, spatial if dead, in the section frame if ``follower`` (default 0).
        follower: whether :math:`M` is a follower moment.
        steps: number of equal load steps (continuation); more are inserted on failure.
        rtol: DOP853 relative tolerance.
        atol: DOP853 absolute tolerance (the states are nondimensional).
        tol: Newton tolerance on the nondimensional end residual.
        n_grid: number of grid points of the returned fields.

    Returns:
        The converged :class:`KirchhoffSolution`.

    Raises:
        ValueError: for invalid input.
        ConvergenceError: if a load step fails after all bisections.
    """
    if int(steps) < 1:
        raise ValueError(f"steps must be >= 1, got {steps!r}")
    if int(n_grid) < 2:
        raise ValueError(f"n_grid must be >= 2, got {n_grid!r}")
    rod = _Rod.checked(section, length, K0, r0, Lambda0, rtol, atol)
    f_full = _vector("F", F) / rod.force_scale
    m_full = _vector("M", M) / rod.moment_scale
    scale = max(1.0, float(np.linalg.norm(f_full)), float(np.linalg.norm(m_full)))
    tol_abs = float(tol) * scale
    # Tangent columns: delta m(0) = E_j (the Newton Jacobian) and delta n = F~ (the load
    # derivative of the end state, for the Euler predictor of the continuation).
    cols = np.zeros((4, _NT))
    cols[0:3, 6:9] = np.eye(3)
    cols[3, 9:12] = f_full

    def residual(sol: OptimizeResult, lam: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """End residual, its Jacobian in m~0 and its derivative in the load factor."""
        y = sol.y[:, -1]
        m_l = y[7:10]
        t = y[_NB:].reshape(4, _NT)
        if follower:
            frame = _quat_to_matrix_1(*y[3:7])
            # delta(Lambda^T m) = Lambda^T delta m - delta theta x (Lambda^T m)
            m_l = m_l @ frame
            d_end = t[:, 6:9] @ frame - _cross(t[:, 3:6], m_l)
        else:
            d_end = t[:, 6:9]
        return m_l - lam * m_full, d_end[0:3].T, d_end[3] - m_full

    def shoot(m0: np.ndarray, lam: float, *, dense: bool = False) -> OptimizeResult | None:
        sol = rod.integrate(m0, lam * f_full, cols, dense=dense)
        return sol if sol.success else None

    def newton(m0: np.ndarray, lam: float):
        sol = shoot(m0, lam)
        if sol is None:
            return None
        res, jac, dlam = residual(sol, lam)
        norm = float(np.linalg.norm(res))
        for it in range(_MAX_NEWTON + 1):
            if norm <= tol_abs:
                return m0, sol, norm, it, res, jac, dlam
            if it == _MAX_NEWTON:
                return None
            try:
                step = -np.linalg.solve(jac, res)
            except np.linalg.LinAlgError:
                return None
            # Trust region: a change of m~0 by one rotates the tip by about a radian, so a
            # longer step would jump towards another equilibrium (or a coiled trial shot).
            radius = 1.0 + 0.5 * float(np.linalg.norm(m0))
            length = float(np.linalg.norm(step))
            if length > radius:
                step *= radius / length
            t = 1.0
            while True:
                trial = m0 + t * step
                sol_t = shoot(trial, lam)
                if sol_t is not None:
                    res_t, jac_t, dlam_t = residual(sol_t, lam)
                    norm_t = float(np.linalg.norm(res_t))
                    if norm_t <= tol_abs or norm_t < (1.0 - 1e-4 * t) * norm:
                        break
                t *= 0.5
                if t < 1.0 / 64.0:
                    return None
            m0, sol, res, jac, dlam, norm = trial, sol_t, res_t, jac_t, dlam_t, norm_t
        return None

    # lambda = 0: the unloaded rod (m = 0, K = K0) is exact.
    sol = shoot(np.zeros(3), 0.0)
    if sol is None:
        raise ConvergenceError("Kirchhoff shooting: the unloaded rod could not be integrated")
    res, jac, dlam = residual(sol, 0.0)
    state = (np.zeros(3), sol, 0.0, 0, res, jac, dlam)
    ref_tip = rod.r0 + rod.L * sol.y[0:3, -1]
    iterations = 0
    lam_done = 0.0
    targets = [k / int(steps) for k in range(1, int(steps) + 1)]
    cuts = 0
    while targets:
        lam = targets[0]
        m0, _, _, _, res, jac, dlam = state
        # Euler predictor: R + J dm0 + (dR/dlambda) dlambda = 0.
        try:
            guess = m0 - np.linalg.solve(jac, res + dlam * (lam - lam_done))
        except np.linalg.LinAlgError:
            guess = m0
        out = newton(guess, lam)
        if out is None:
            cuts += 1
            if cuts > _MAX_CUTS:
                raise ConvergenceError(
                    f"Kirchhoff shooting failed at load factor {lam!r} after {_MAX_CUTS} cuts"
                )
            targets.insert(0, 0.5 * (lam_done + lam))
            continue
        state = out
        iterations += out[3]
        lam_done = targets.pop(0)
        cuts = 0

    m0, _, norm = state[0], state[1], state[2]
    # The same shot again with dense output: identical steps, so the same trajectory.
    sol = shoot(m0, 1.0, dense=True)

    s_nd = np.linspace(0.0, 1.0, int(n_grid))
    y = sol.sol(s_nd)[:_NB]
    y[:, 0] = np.concatenate([np.zeros(3), rod.q0, m0])  # exact initial state
    y[:, -1] = sol.y[:_NB, -1]
    r, frames, m = rod.to_dimensional(y)
    curvature = (np.einsum("nij,ni->nj", frames, m) / section.bending_torsion) + rod.k0 / rod.L
    tip = sol.y[:_NB, -1:]
    tip_r, tip_frames, _ = rod.to_dimensional(tip)
    ode = sol.sol

    def dense(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return rod.to_dimensional(ode(s / rod.L)[:_NB])

    return KirchhoffSolution(
        s=rod.L * s_nd,
        r=r,
        frames=frames,
        n=f_full * rod.force_scale,
        m=m,
        curvature=curvature,
        tip_position=tip_r[0],
        tip_frame=tip_frames[0],
        m0=m0 * rod.moment_scale,
        residual=norm * rod.moment_scale,
        length=rod.L,
        newton_iterations=iterations,
        _dense=dense,
        reference_tip=ref_tip,
    )


# --------------------------------------------------------------------------- benchmarks


def rectangle_torsion_constant_series(b: float, h: float, *, terms: int = 20000) -> float:
    r"""Saint-Venant torsion constant of a solid :math:`b\times h` rectangle, :math:`b \le h`.

    Exact series of the Prandtl stress function (Timoshenko & Goodier, section 109):

    .. math::

        J = \frac13\,b^3 h\left[1 - \frac{192}{\pi^5}\frac{b}{h}
            \sum_{n = 1, 3, 5, \dots} \frac{\tanh(n\pi h/(2b))}{n^5}\right],

    summed directly over ``terms`` odd :math:`n`, from the smallest term (the neglected tail
    is below :math:`(2\,\text{terms})^{-4}/8`, i.e. :math:`10^{-19}` for 20000 terms). The
    square gives :math:`J = 0.140577014955\,b^4`.
    The arguments are swapped if :math:`b > h`.

    Args:
        b: one side (> 0).
        h: the other side (> 0).
        terms: number of odd terms.
    """
    if not (b > 0.0 and h > 0.0 and math.isfinite(b) and math.isfinite(h)):
        raise ValueError(f"sides must be finite and > 0, got {b!r}, {h!r}")
    b, h = min(b, h), max(b, h)
    n = np.arange(1, 2 * int(terms), 2, dtype=float)[::-1]
    series = float(np.sum(np.tanh(n * math.pi * h / (2.0 * b)) / n**5))
    return b**3 * h / 3.0 * (1.0 - 192.0 / math.pi**5 * (b / h) * series)


def bathe_bolourchi_bend(
    P: float,
    *,
    J: float | None = None,
    steps: int = 6,
    rtol: float = _RTOL,
    atol: float = _ATOL,
    n_grid: int = _N_GRID,
) -> KirchhoffSolution:
    r"""Kirchhoff reference of the Bathe-Bolourchi (1979) 45-degree bend under a dead tip load.

    A circular arc of radius :math:`R = 100` and angle :math:`45^\circ` in the :math:`xy` plane
    starts at the origin along :math:`E_1` and curves towards :math:`+E_2` (centre
    :math:`(0, 100, 0)`): :math:`\Lambda_0 = [E_2\ E_3\ E_1]`, :math:`K^0 = (0, 1/R, 0)`,
    :math:`L = 25\pi`. Unit square section, :math:`E = 10^7`, :math:`G = E/2`:
    :math:`EA = 10^7`, :math:`EI_1 = EI_2 = 10^7/12`, :math:`GJ = G J`. Clamped at
    :math:`s = 0`, dead tip force :math:`P E_3` out of the plane. Literature (shear-deformable
    elements, 3-4 digits): Simo & Vu-Quoc 1986 (:math:`J = 1/6`), 8 elements: tip
    (58.84, 22.33, 40.08), (52.32, 18.62, 48.39), (47.23, 15.79, 53.37) at
    :math:`P = 300, 450, 600`. Kirchhoff values are tabulated in the module docstring.

    Args:
        P: tip load along :math:`E_3`.
        J: torsion constant (default: exact Saint-Venant constant of the unit square,
            :func:`rectangle_torsion_constant_series`; Simo & Vu-Quoc used 1/6).
        steps: load steps of the continuation.
        rtol: DOP853 relative tolerance.
        atol: DOP853 absolute tolerance.
        n_grid: number of grid points of the returned fields.

    Returns:
        The converged :class:`KirchhoffSolution`.
    """
    young = 1e7
    shear = young / 2.0
    radius = 100.0
    torsion = rectangle_torsion_constant_series(1.0, 1.0) if J is None else float(J)
    section = KirchhoffSection(EA=young, EI1=young / 12.0, EI2=young / 12.0, GJ=shear * torsion)
    frame = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])  # [E2 E3 E1]
    return kirchhoff_rod(
        section,
        radius * math.pi / 4.0,
        K0=np.array([0.0, 1.0 / radius, 0.0]),
        Lambda0=frame,
        F=np.array([0.0, 0.0, float(P)]),
        steps=steps,
        rtol=rtol,
        atol=atol,
        n_grid=n_grid,
    )


def greenhill_clamped_critical_moment(EI: float, L: float) -> float:
    r"""Critical twisting moment of an isotropic rod clamped at both ends (Greenhill problem).

    Straight rod along :math:`E_3`, both ends fixed in position and tangent direction, loaded
    by an axial twisting moment :math:`T` and no axial force. Linearise about the straight
    twisted state with the complex deflection :math:`w = u + iv`: the tangent is
    :math:`t \approx (u', v', 1)`, and for an isotropic section
    :math:`m = EI\,t\times t' + (m\cdot t)\,t` with :math:`m\cdot t = T` constant
    (:math:`(m\cdot t)' = m\cdot t' = 0`), so the transverse moment is
    :math:`m_x + i m_y = i EI\,w'' + T w'` (independent of :math:`GJ`). The contact force is
    the constant transverse reaction :math:`Q = Q_x + iQ_y` (first order) and
    :math:`t\times n \approx i Q` in complex form, so :math:`m' + t\times n = 0` reads

    .. math::

        EI\,w''' - iT\,w'' = -Q, \qquad\text{hence}\qquad EI\,w'''' - iT\,w''' = 0,

    with the basis :math:`\{e^{i\mu z}, 1, z, z^2\}`, :math:`\mu = T/EI`. The clamped conditions
    :math:`w = w' = 0` at :math:`z = 0, L` give, with :math:`x = \mu L`, the determinant

    .. math::

        \det\begin{pmatrix}1&1&0&0\\ ix&0&1&0\\ e^{ix}&1&1&1\\ ixe^{ix}&0&1&2\end{pmatrix}
        = ix(1 + e^{ix}) - 2(e^{ix} - 1)
        = 2i\,e^{ix/2}\bigl(x\cos\tfrac x2 - 2\sin\tfrac x2\bigr),

    which vanishes for :math:`\tan(x/2) = x/2`. The first positive root is
    :math:`x/2 = 4.493409457909064`, so :math:`T_{cr} = 8.986818915818128\,EI/L` (the
    textbook value :math:`2\times4.4934`). The root is computed with ``brentq`` on
    :math:`\sin y - y\cos y` in :math:`(\pi, 3\pi/2)`.

    Args:
        EI: bending stiffness (the same about both axes).
        L: rod length.

    Returns:
        :math:`T_{cr}` (either sign of the moment).
    """
    if not (EI > 0.0 and L > 0.0 and math.isfinite(EI) and math.isfinite(L)):
        raise ValueError(f"EI and L must be finite and > 0, got {EI!r}, {L!r}")
    y = brentq(
        lambda y: math.sin(y) - y * math.cos(y),
        math.pi + 0.1,
        1.5 * math.pi - 1e-9,
        xtol=1e-15,
        rtol=4.0 * np.finfo(float).eps,
    )
    return 2.0 * y * EI / L


def greenhill_pinned_critical_moment(EI: float, L: float) -> float:
    r"""Greenhill critical moment of an isotropic rod with ball joints at both ends.

    Same linearisation as :func:`greenhill_clamped_critical_moment`, with
    :math:`w(0) = w(L) = 0` and the transverse end moments zero (the end moment is the dead
    axial moment :math:`T E_3`): :math:`iEI\,w'' + Tw' = 0` at both ends. For
    :math:`w = Ae^{i\mu z} + B + Cz + Dz^2` this forces :math:`C = D = 0` and then
    :math:`A(e^{i\mu L} - 1) = 0`: :math:`T_{cr} = 2\pi EI/L`, Greenhill's classical value (a
    dead axial moment on ball joints is not conservative; this is the singularity of the
    linearised equilibrium problem, not an energy criterion).

    Args:
        EI: bending stiffness.
        L: rod length.
    """
    if not (EI > 0.0 and L > 0.0 and math.isfinite(EI) and math.isfinite(L)):
        raise ValueError(f"EI and L must be finite and > 0, got {EI!r}, {L!r}")
    return 2.0 * math.pi * EI / L
