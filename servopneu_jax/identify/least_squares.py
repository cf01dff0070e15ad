"""Levenberg-Marquardt and the Gauss-Newton uncertainty, shared by every identification.

Parameters live in an unconstrained space theta (logs of the positive ones: bounds by
reparametrisation); residual Jacobians come from forward-mode AD (`jax.jacfwd`: a few
parameters against thousands of residuals).

Two linearisations share one solver:
- `DenseSystem` (J, r): any problem with a handful of parameters (the valve);
- `BlockArrowSystem`: global parameters plus a few local unknowns per block of residuals
  that enter that block only (multiple shooting: each window's initial state). The normal
  equations are then block-arrow shaped and are solved through the Schur complement of the
  local blocks (as in bundle adjustment): O(windows) work instead of O(windows^3).

Uncertainty: cov(theta) = s^2 (J^T J)^-1 with s^2 = RSS / (N - p), inflated by
(1 + rho) / (1 - rho) where rho is the lag-1 autocorrelation of the residuals: output-error
residuals are far from white (drifts, quantisation), and the plain formula would claim N
independent samples where there are about N (1 - rho) / (1 + rho) (the AR(1) effective sample
size). For the block-arrow system the global block of the inverse is the inverse of the Schur
complement (the local unknowns are marginalised, not fixed). Directions with eigenvalues below
1e-12 of the largest (after column scaling) get the variance of that floor: such parameters
come out with huge standard errors, which is what they are.
"""

import dataclasses
import time

import jax
import numpy as np

EIGENVALUE_FLOOR = 1e-12


def _floored_inverse(matrix):
    """Inverse of a symmetric positive semi-definite matrix, scaled to unit diagonal first and
    its eigenvalues floored at EIGENVALUE_FLOOR of the largest."""
    scale = np.sqrt(np.maximum(np.diag(matrix), 0.0))
    scale = np.where(scale > 0.0, scale, 1.0)
    scaled = matrix / np.outer(scale, scale)
    eigenvalues, vectors = np.linalg.eigh(scaled)
    floor = EIGENVALUE_FLOOR * max(float(np.max(eigenvalues)), 1e-300)
    inverse = (vectors / np.maximum(eigenvalues, floor)) @ vectors.T
    return inverse / np.outer(scale, scale)


def _damped(matrix, lam):
    """matrix + lam diag(matrix) (Marquardt's scaling), batched over leading axes."""
    diagonal = np.diagonal(matrix, axis1=-2, axis2=-1)
    floor = 1e-12 * np.maximum(np.max(diagonal, axis=-1, keepdims=True), 1e-300)
    eye = np.eye(matrix.shape[-1])
    return matrix + lam * np.maximum(diagonal, floor)[..., None, :] * eye


@dataclasses.dataclass(frozen=True, eq=False)
class DenseSystem:
    """The linearisation J (N x p), r (N,) of a small least-squares problem.

    Example (fitting y = 2 + 3 t from theta = 0: one undamped step is the least-squares
    solution):

    >>> t = np.linspace(0.0, 1.0, 11)
    >>> J = np.stack([np.ones_like(t), t], axis=1)  # the line a + b t
    >>> system = DenseSystem(J, -(2.0 + 3.0 * t))
    >>> system.step(0.0).round(12).tolist(), system.parameter_count()
    ([2.0, 3.0], 2)
    """

    jacobian: np.ndarray
    residuals: np.ndarray

    def step(self, lam):
        """The Levenberg-Marquardt step for damping `lam` (dense normal equations).

        Example (damping shortens the step):

        >>> t = np.linspace(0.0, 1.0, 11)
        >>> J = np.stack([np.ones_like(t), t], axis=1)  # the line a + b t
        >>> system = DenseSystem(J, -(2.0 + 3.0 * t))
        >>> bool(np.linalg.norm(system.step(1.0)) < np.linalg.norm(system.step(0.0)))
        True
        """
        J, r = self.jacobian, self.residuals
        return np.linalg.solve(_damped(J.T @ J, lam), -(J.T @ r))

    def parameter_count(self):
        """The number of unknowns.

        Example:

        >>> DenseSystem(np.zeros((5, 3)), np.zeros(5)).parameter_count()
        3
        """
        return self.jacobian.shape[1]

    def inverse_hessian(self):
        """(J^T J)^-1, floored (module docstring).

        Example (the line's: the slope's variance factor 1 / sum (t - mean t)^2 = 0.909):

        >>> t = np.linspace(0.0, 1.0, 11)
        >>> J = np.stack([np.ones_like(t), t], axis=1)  # the line a + b t
        >>> DenseSystem(J, np.zeros(11)).inverse_hessian().round(4).tolist()
        [[0.3182, -0.4545], [-0.4545, 0.9091]]
        """
        return _floored_inverse(self.jacobian.T @ self.jacobian)


@dataclasses.dataclass(frozen=True, eq=False)
class BlockArrowSystem:
    """Global Jacobian `J_global` (blocks, n, p), local `J_local` (blocks, n, q), `residuals`
    (blocks, n); the unknown vector is [theta (p), local (blocks * q, block-major)].

    Example (two lines with one slope and their own offsets, 1 + 3 t and 5 + 3 t: the step
    from zero is the dense least-squares solution [slope, offset 1, offset 2]):

    >>> t = np.linspace(0.0, 1.0, 11)
    >>> J_global = np.stack([t[:, None], t[:, None]])  # a shared slope ...
    >>> J_local = np.ones((2, 11, 1))  # ... and an offset per block
    >>> system = BlockArrowSystem(J_global, J_local, -np.stack([1.0 + 3.0 * t, 5.0 + 3.0 * t]))
    >>> system.step(0.0).round(12).tolist(), system.parameter_count()
    ([3.0, 1.0, 5.0], 3)
    """

    J_global: np.ndarray
    J_local: np.ndarray
    residuals: np.ndarray

    def _schur(self, lam):
        Jg, Jl, r = self.J_global, self.J_local, self.residuals
        A = _damped(np.einsum("bni,bnj->ij", Jg, Jg), lam) if Jg.shape[-1] else np.zeros((0, 0))
        B = np.einsum("bni,bnj->bij", Jg, Jl)
        D = np.einsum("bni,bnj->bij", Jl, Jl)
        # undamped (the covariance): a local unknown without influence is marginalised by the
        # pseudo-inverse (it carries no information about the global ones)
        D_inv = np.linalg.inv(_damped(D, lam)) if lam > 0 else np.linalg.pinv(D, hermitian=True)
        g_global = np.einsum("bni,bn->i", Jg, r)
        g_local = np.einsum("bni,bn->bi", Jl, r)
        S = A - np.einsum("bij,bjk,blk->il", B, D_inv, B)
        rhs = -g_global + np.einsum("bij,bjk,bk->i", B, D_inv, g_local)
        return S, rhs, B, D_inv, g_local

    def step(self, lam):
        """The Levenberg-Marquardt step for damping `lam`, per-window unknowns eliminated
        (Schur).

        Example (damped, the step is shorter than the undamped solution):

        >>> t = np.linspace(0.0, 1.0, 11)
        >>> J_global = np.stack([t[:, None], t[:, None]])  # a shared slope ...
        >>> J_local = np.ones((2, 11, 1))  # ... and an offset per block
        >>> system = BlockArrowSystem(J_global, J_local, -np.stack([1.0 + 3.0 * t, 5.0 + 3.0 * t]))
        >>> bool(np.linalg.norm(system.step(1.0)) < np.linalg.norm(system.step(0.0)))
        True
        """
        S, rhs, B, D_inv, g_local = self._schur(lam)
        delta_global = np.linalg.solve(S, rhs) if S.size else np.zeros(0)
        delta_local = -np.einsum("bij,bj->bi", D_inv,
                                 g_local + np.einsum("bji,j->bi", B, delta_global))
        return np.concatenate([delta_global, delta_local.ravel()])

    def parameter_count(self):
        """The number of unknowns: shared plus every window's own.

        Example (1 shared + 3 blocks x 2 local):

        >>> BlockArrowSystem(np.zeros((3, 4, 1)), np.zeros((3, 4, 2)), np.zeros((3, 4))).parameter_count()
        7
        """
        return self.J_global.shape[-1] + self.J_local.shape[0] * self.J_local.shape[-1]

    def inverse_hessian(self):
        """The global block of (J^T J)^-1: the inverse of the undamped Schur complement.

        Example (the slope's: 1 / (2 sum (t - mean t)^2), the offsets marginalised):

        >>> t = np.linspace(0.0, 1.0, 11)
        >>> J_global = np.stack([t[:, None], t[:, None]])  # a shared slope ...
        >>> J_local = np.ones((2, 11, 1))  # ... and an offset per block
        >>> system = BlockArrowSystem(J_global, J_local, -np.stack([1.0 + 3.0 * t, 5.0 + 3.0 * t]))
        >>> system.inverse_hessian().round(6).tolist()
        [[0.454545]]
        """
        S = self._schur(0.0)[0]
        return _floored_inverse(S) if S.size else np.zeros((0, 0))


@dataclasses.dataclass(frozen=True)
class LeastSquaresResult:
    """`theta` (numpy), `system` (the linearisation at it), `cost` = 0.5 |r|^2, `steps` taken,
    `converged` (bool), `history` (cost per accepted step), `seconds` of wall time.

    Example (the costs of the accepted steps fall):

    >>> import jax.numpy as jnp
    >>> t = jnp.linspace(0.0, 1.0, 11)
    >>> result = levenberg_marquardt(lambda th: th[0] + th[1] * t - (2.0 + 3.0 * t), np.zeros(2))
    >>> result.converged, all(a >= b for a, b in zip(result.history, result.history[1:]))
    (True, True)
    """

    theta: np.ndarray
    system: object
    cost: float
    steps: int
    converged: bool
    history: tuple
    seconds: float


def dense_linearisation(residual_fn):
    """theta -> DenseSystem by `jax.jacfwd` of a JAX-traceable residual function.

    Example:

    >>> import jax.numpy as jnp
    >>> t = jnp.linspace(0.0, 1.0, 11)
    >>> system = dense_linearisation(lambda th: th[0] + th[1] * t)(np.zeros(2))
    >>> system.jacobian.shape, system.jacobian[-1].tolist()
    ((11, 2), [1.0, 1.0])
    """
    both = jax.jit(jax.jacfwd(lambda th: (residual_fn(th),) * 2, has_aux=True))

    def linearise(theta):
        J, r = both(theta)
        return DenseSystem(np.asarray(J), np.asarray(r))

    return linearise


def levenberg_marquardt(residual_fn, theta0, linearise=None, max_steps=60, rtol=1e-6,
                        damping=1e-3, progress=None, resume=None, on_step=None):
    """Minimise 0.5 |residual_fn(theta)|^2 by Levenberg-Marquardt with Marquardt's scaling.

    **Arguments:** `residual_fn` (JAX-traceable, theta -> r, any shape); `theta0`;
    `linearise(theta)` -> a system (`DenseSystem` by default, `BlockArrowSystem` for
    structured problems); `max_steps` (accepted or rejected); `rtol`: converged when an
    accepted step lowers the cost by less than this fraction, or when no step lowers it at
    any damping; `damping` the initial lambda; `progress(step, cost)` after each step;
    `on_step(state)` after each step with the solver's whole state (a dict: theta, lam,
    steps, cost, history, converged, done, seconds); `resume` such a state: the solve goes on
    from it exactly as it would have gone on (a `done` state returns at once, after one
    linearisation at its theta). The identification checkpoints (`identify/journal.py`)
    are these states.

    Example (the line y = 2 + 3 t from theta = 0):

    >>> import jax.numpy as jnp
    >>> t = jnp.linspace(0.0, 1.0, 11)
    >>> result = levenberg_marquardt(lambda th: th[0] + th[1] * t - (2.0 + 3.0 * t), np.zeros(2))
    >>> result.theta.round(9).tolist(), result.converged
    ([2.0, 3.0], True)
    """
    start = time.perf_counter()
    residual = jax.jit(residual_fn)
    linearise = linearise or dense_linearisation(residual_fn)
    if resume is not None:
        theta, lam, first = np.asarray(resume["theta"], dtype=float), resume["lam"], \
            resume["steps"] + 1
        cost, history, converged = resume["cost"], list(resume["history"]), resume["converged"]
        start -= resume["seconds"]
        system = linearise(theta)
        if resume["done"]:
            return LeastSquaresResult(theta=theta, system=system, cost=cost,
                                      steps=resume["steps"], converged=converged,
                                      history=tuple(history), seconds=resume["seconds"])
    else:
        theta = np.asarray(theta0, dtype=float)
        system = linearise(theta)
        cost = 0.5 * float(np.sum(np.square(system.residuals)))
        if not np.isfinite(cost):
            raise FloatingPointError("the residuals are not finite at the initial guess")
        history, converged, lam, first = [cost], False, damping, 1
    steps = first - 1
    for steps in range(first, max_steps + 1):
        candidate = theta + system.step(lam)
        cost_new = 0.5 * float(np.sum(np.square(np.asarray(residual(candidate)))))
        linearised = None
        if np.isfinite(cost_new) and cost_new < cost:
            linearised = linearise(candidate)
            if not all(np.all(np.isfinite(a)) for a in vars(linearised).values()):
                linearised = None  # a non-finite derivative: treat the step as rejected
        if linearised is not None:
            decrease = (cost - cost_new) / cost
            theta, cost, system = candidate, cost_new, linearised
            history.append(cost)
            lam = max(lam / 3.0, 1e-9)
            converged = decrease < rtol
        else:
            lam *= 4.0
            converged = lam > 1e8
        if progress is not None:
            progress(steps, cost)
        if on_step is not None:
            on_step({"theta": theta, "lam": lam, "steps": steps, "cost": cost,
                     "history": list(history), "converged": converged,
                     "done": converged or steps == max_steps,
                     "seconds": time.perf_counter() - start})
        if converged:
            break
    return LeastSquaresResult(theta=theta, system=system, cost=cost, steps=steps,
                              converged=converged, history=tuple(history),
                              seconds=time.perf_counter() - start)


def lag_one_autocorrelation(r):
    """rho = sum r_k r_k+1 / sum r_k^2 along the last axis (pooled), clipped to [0, 0.999].

    Example (a constant residual is strongly correlated, an alternating one not at all):

    >>> import numpy as np
    >>> lag_one_autocorrelation(np.ones(5))
    0.8
    >>> lag_one_autocorrelation(np.array([1.0, -1.0, 1.0, -1.0]))
    0.0
    """
    r = np.asarray(r)
    r = r.reshape(-1, r.shape[-1]) if r.ndim > 1 else r[None]
    denominator = float(np.sum(r * r))
    if denominator == 0.0:
        return 0.0
    return float(np.clip(np.sum(r[:, :-1] * r[:, 1:]) / denominator, 0.0, 0.999))


@dataclasses.dataclass(frozen=True)
class Uncertainty:
    """`covariance` and `stderr` of the global theta, `correlation` matrix, residual variance
    `s2`, the residuals' lag-1 autocorrelation `rho` and the variance `inflation` it implies.

    Example (white residuals: no inflation):

    >>> import jax.numpy as jnp
    >>> t = jnp.linspace(0.0, 1.0, 11)
    >>> y = 2.0 + 3.0 * t + 0.1 * jnp.array([1.0, -1.0] * 5 + [1.0])
    >>> system = dense_linearisation(lambda th: th[0] + th[1] * t - y)(np.array([2.0, 3.0]))
    >>> uncertainty = gauss_newton_uncertainty(system, serial=False)
    >>> uncertainty.rho, uncertainty.inflation
    (0.0, 1.0)
    """

    covariance: np.ndarray
    stderr: np.ndarray
    correlation: np.ndarray
    s2: float
    rho: float
    inflation: float


def gauss_newton_uncertainty(system, serial=True):
    """The Gauss-Newton covariance of the (global) parameters at a solution (module docstring).

    `serial`: the residuals are a time series (inflate for their autocorrelation); False for
    residuals of unrelated quantities (a table of targets), where a lag has no meaning.

    Example (at the true line with +-0.1 residuals: s^2 = RSS / (N - p) = 0.11 / 9, and the
    ordinary least-squares standard errors):

    >>> import jax.numpy as jnp
    >>> t = jnp.linspace(0.0, 1.0, 11)
    >>> y = 2.0 + 3.0 * t + 0.1 * jnp.array([1.0, -1.0] * 5 + [1.0])
    >>> system = dense_linearisation(lambda th: th[0] + th[1] * t - y)(np.array([2.0, 3.0]))
    >>> uncertainty = gauss_newton_uncertainty(system, serial=False)
    >>> round(uncertainty.s2, 6), uncertainty.stderr.round(4).tolist()
    (0.012222, [0.0624, 0.1054])
    """
    r = np.asarray(system.residuals)
    s2 = float(np.sum(r * r)) / max(r.size - system.parameter_count(), 1)
    rho = lag_one_autocorrelation(r) if serial else 0.0
    inflation = (1.0 + rho) / (1.0 - rho)
    covariance = s2 * inflation * system.inverse_hessian()
    stderr = np.sqrt(np.diag(covariance))
    with np.errstate(invalid="ignore", divide="ignore"):
        correlation = covariance / np.outer(stderr, stderr)
    return Uncertainty(covariance=covariance, stderr=stderr, correlation=correlation, s2=s2,
                       rho=rho, inflation=inflation)
