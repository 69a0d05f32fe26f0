"""Approximate GP-classification inference: the SE-ARD kernel, Laplace and EP.

Pure functions over arrays, following Rasmussen & Williams (2006), "Gaussian Processes for
Machine Learning" (GPML), Algorithms 3.1, 3.5, 3.6, 5.1 and 5.2, and the GPML toolbox's
conventions (hyperparameters in log space; negative log marginal likelihood ``nlml``).

Every inference returns a ``Posterior`` from which predictions are
    latent mean  m* + k*ᵀ alpha
    latent var   k** − ‖L⁻¹ (sqrt_w ∘ k*)‖²,  L Lᵀ = I + diag(sqrt_w) K diag(sqrt_w),
and the gradient of ``nlml`` in every hyperparameter, analytic (checked against finite
differences in tests).

EP here updates all sites in parallel and recomputes the posterior by one Cholesky per sweep
(O(n³) per sweep, against O(n³) per sweep with n rank-one updates for GPML's sequential
schedule, but with BLAS-3 speed). Both schedules share the same fixed points, and sweeps run
to a tight tolerance, so the result equals GPML's converged EP.
"""

from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_triangular
from scipy.linalg.blas import dtrsv
from scipy.linalg.lapack import dpotrf, dpotri, dtrtri

from grasplab.errors import LearnError


def scaled_inputs(X: np.ndarray, length_scale: np.ndarray) -> np.ndarray:
    """U = X / ℓ, column-wise: (n, d)."""
    return X / length_scale[None, :]


def se_kernel(U: np.ndarray, V: np.ndarray, signal_var: float, out: np.ndarray | None = None) -> np.ndarray:
    """Squared-exponential kernel on length-scaled inputs.

    k(u, v) = σ_f² exp(−½ ‖u − v‖²), with u = x / ℓ (ARD when ℓ differs per feature).

    Args:
        U: (n, d) scaled inputs.
        V: (m, d) scaled inputs.
        signal_var: σ_f².
        out: optional (n, m) C-ordered buffer to compute into (no temporaries of that size:
            fresh large arrays cost page faults that dominate at n ≈ 500).

    Returns:
        (n, m) kernel matrix (``out`` when given).
    """
    K = np.matmul(U, V.T, out=out)
    K *= -2.0
    K += (U * U).sum(1)[:, None]
    K += (V * V).sum(1)[None, :]
    np.maximum(K, 0.0, out=K)
    K *= -0.5
    np.exp(K, out=K)
    K *= signal_var
    return K


def kernel_traces(M: np.ndarray, K: np.ndarray, U: np.ndarray, overwrite: bool = False) -> tuple[np.ndarray, float]:
    """Σ_ij M_ij ∂K_ij/∂θ for θ = log ℓ_d (each d) and θ = log σ_f.

    ∂K/∂log ℓ_d = K ∘ (u_d,i − u_d,j)² and ∂K/∂log σ_f = 2K. With P = M ∘ K symmetric,
    Σ_ij P_ij (u_i − u_j)² = 2 Σ_i u_i² (P1)_i − 2 uᵀ P u, which costs O(n² d), not O(n² d) memory.

    Args:
        M: (n, n) symmetric weight matrix.
        K: (n, n) kernel matrix.
        U: (n, d) scaled inputs.
        overwrite: compute P = M ∘ K in M's memory (M is destroyed).

    Returns:
        ((d,) traces for the log length-scales, trace for log σ_f).
    """
    P = np.multiply(M, K, out=M if overwrite else None)
    row = P.sum(1)
    per_dim = 2.0 * ((U * U).T @ row) - 2.0 * (U * (P @ U)).sum(0)
    return per_dim, 2.0 * row.sum()


def kernel_traces_outer(a: np.ndarray, K: np.ndarray, U: np.ndarray) -> tuple[np.ndarray, float]:
    """``kernel_traces(np.outer(a, a), K, U)`` without forming the (n, n) outer product.

    With P = (a aᵀ) ∘ K: (P1)_i = a_i (Ka)_i and (P u)_i = a_i (K (a ∘ u))_i, so one
    (n, n) × (n, d + 1) product gives every trace.
    """
    KA = K @ np.column_stack([a, a[:, None] * U])
    row = a * KA[:, 0]
    per_dim = 2.0 * ((U * U).T @ row) - 2.0 * (U * (a[:, None] * KA[:, 1:])).sum(0)
    return per_dim, 2.0 * row.sum()


def kernel_matvecs(K: np.ndarray, U: np.ndarray, g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(∂K/∂θ) g for every θ = log ℓ_d (columns) and θ = log σ_f.

    (∂K/∂log ℓ_d g)_i = u_i² (Kg)_i − 2 u_i (K(u∘g))_i + (K(u²∘g))_i.

    Returns:
        ((n, d) matrix whose column d is ∂K/∂log ℓ_d g, (n,) vector 2Kg).
    """
    d = U.shape[1]
    Ug = U * g[:, None]
    KG = K @ np.column_stack([g, Ug, U * Ug])  # one (n, n) × (n, 2d + 1) product
    Kg = KG[:, 0]
    return U * U * Kg[:, None] - 2.0 * U * KG[:, 1 : d + 1] + KG[:, d + 1 :], 2.0 * Kg


@dataclass(frozen=True)
class Posterior:
    """A Gaussian approximation to the GP posterior at the training inputs.

    Attributes:
        alpha: (n,) predictive weights: latent mean at x* is m(x*) + k*ᵀ alpha.
        sqrt_w: (n,) square roots of the site precisions (EP) or of −∇² log p (Laplace).
        chol: (n, n) lower Cholesky factor L of I + diag(sqrt_w) K diag(sqrt_w).
        nlml: negative log marginal likelihood of the approximation.
        warm: what the next inference at nearby hyperparameters may start from
            (Laplace: alpha; EP: (site precisions, site natural means)).
        iterations: Newton steps (Laplace) or sweeps (EP) taken.
    """

    alpha: np.ndarray
    sqrt_w: np.ndarray
    chol: np.ndarray
    nlml: float
    warm: object
    iterations: int

    def latent(self, Ks: np.ndarray, kss: np.ndarray, mean_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Latent predictive mean and variance.

        Args:
            Ks: (m, n) kernel between test and training inputs.
            kss: (m,) prior variance at the test inputs.
            mean_s: (m,) prior mean at the test inputs.

        Returns:
            ((m,) mean, (m,) variance ≥ 0).
        """
        mu = mean_s + Ks @ self.alpha
        v = solve_triangular(self.chol, self.sqrt_w[:, None] * Ks.T, lower=True, check_finite=False)
        return mu, np.maximum(kss - (v * v).sum(0), 0.0)


class Workspace:
    """Reusable (n, n) buffers for repeated inference on one training set.

    At a few hundred rows, allocating a fresh (n, n) array costs about as much as a Cholesky
    factorisation (the memory comes back from the OS page by page), so the optimiser loop
    computes its kernel, factor and inverse into these buffers instead. A ``Posterior`` made
    with a workspace refers to its ``L`` buffer: it is valid until the workspace is used again.
    """

    def __init__(self, n: int):
        self.n = n
        self.K = np.empty((n, n))
        self.L = np.empty((n, n), order="F")
        self.Z = np.empty((n, n), order="F")
        self.T = np.empty((n, n))
        self.lower = np.asfortranarray(np.tril(np.ones((n, n))))


def _factor(sqrt_w: np.ndarray, K: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Lower Cholesky factor of B = I + W^½ K W^½, computed in ``out`` (Fortran order).

    Without ``out`` the factor's upper triangle is zero; with it, the upper triangle holds
    leftovers (every consumer reads the lower triangle only).
    """
    n = K.shape[0]
    clean = out is None
    B = np.empty((n, n), order="F") if out is None else out
    # K is symmetric, so K.T (a free Fortran-ordered view) has the same entries.
    np.multiply(K.T, sqrt_w[:, None], out=B)
    np.multiply(B, sqrt_w[None, :], out=B)
    B.T.reshape(-1)[:: n + 1] += 1.0
    L, info = dpotrf(B, lower=1, clean=int(clean), overwrite_a=1)
    if info != 0:  # only with non-finite kernels or huge σ_f
        raise LearnError(f"GP inference failed: I + W^½KW^½ is not positive definite (LAPACK potrf info {info})")
    return L


def _solve_b(chol: np.ndarray, v: np.ndarray) -> np.ndarray:
    """B⁻¹ v (n,) from the lower factor, by two BLAS triangular solves (trsv): a quarter of the
    time of scipy's cho_solve, whose LAPACK potrs takes the matrix path even for one vector."""
    return dtrsv(chol, dtrsv(chol, v, lower=1), lower=1, trans=1)


def _b_inverse(chol: np.ndarray, ws: Workspace | None = None) -> np.ndarray:
    """B⁻¹ (n, n, symmetric) from the lower Cholesky factor of B, by LAPACK potri (n³/3 flops).

    Args:
        chol: (n, n) lower factor (its upper triangle is ignored).
        ws: workspace to compute in (the result then lives in ``ws.T``); fresh arrays without.
    """
    n = chol.shape[0]
    buf = np.empty((n, n), order="F") if ws is None else ws.Z
    # potri reads and writes the lower triangle only: zero the upper one so that adding the
    # transpose below mirrors the result.
    np.multiply(chol, ws.lower if ws is not None else np.tri(n), out=buf)
    inv, info = dpotri(buf, lower=1, overwrite_c=1)
    if info != 0:
        raise LearnError(f"GP inference failed: cannot invert I + W^½KW^½ (LAPACK potri info {info})")
    full = np.add(inv, inv.T, out=None if ws is None else ws.T)
    full.reshape(-1)[:: n + 1] *= 0.5
    return full


def _b_inverse_diag(chol: np.ndarray, ws: Workspace | None = None) -> np.ndarray:
    """diag B⁻¹ (n,) from the lower Cholesky factor: column sums of squares of L⁻¹.

    diag(L⁻ᵀ L⁻¹) needs L⁻¹ only (LAPACK trtri), not the whole product that potri forms:
    about a quarter cheaper, and what every EP sweep needs.
    """
    n = chol.shape[0]
    buf = np.empty((n, n), order="F") if ws is None else ws.Z
    np.multiply(chol, ws.lower if ws is not None else np.tri(n), out=buf)  # zero the upper triangle
    inv, info = dtrtri(buf, lower=1, overwrite_c=1)
    if info != 0:
        raise LearnError(f"GP inference failed: cannot invert the factor of I + W^½KW^½ (LAPACK trtri info {info})")
    return np.einsum("ij,ij->j", inv, inv)


def _z_matrix(b_inv: np.ndarray, sqrt_w: np.ndarray) -> np.ndarray:
    """Z = W^½ B⁻¹ W^½ (n, n), so that (K + W⁻¹)⁻¹ = Z, computed in ``b_inv``'s memory."""
    np.multiply(b_inv, sqrt_w[:, None], out=b_inv)
    return np.multiply(b_inv, sqrt_w[None, :], out=b_inv)


#: Below this site precision the shortcut diag Σ = (1 − diag B⁻¹) / w loses digits to
#: cancellation; rows under it take the direct route.
_MIN_W = 1e-6


def _posterior_diag(K: np.ndarray, L: np.ndarray, sqrt_w: np.ndarray, b_inv: np.ndarray | None) -> np.ndarray:
    """diag Σ of Σ = (K⁻¹ + W)⁻¹ = K − K W^½ B⁻¹ W^½ K.

    ``b_inv`` is B⁻¹ (n, n), or only its diagonal (n,), or None.

    Where w > 0, Σ = W^-½ (I − B⁻¹) W^-½, so diag Σ_ii = (1 − (B⁻¹)_ii) / w_i costs nothing
    once B⁻¹ is known. The rows where that cancels (w ≤ _MIN_W: confidently classified points
    under the probit, whose curvature vanishes) take the direct route,
    Σ_ii = K_ii − ‖L⁻¹ (W^½ K e_i)‖²: a triangular solve with one column per such row (n² each,
    not the n³ of all rows).
    """
    w = sqrt_w * sqrt_w
    direct = ~(w > _MIN_W) if b_inv is not None else np.ones(w.shape, bool)
    out = np.empty_like(w)
    if b_inv is not None:
        d = b_inv if b_inv.ndim == 1 else np.diagonal(b_inv)
        out[~direct] = (1.0 - d[~direct]) / w[~direct]
    if direct.any():
        V = solve_triangular(L, sqrt_w[:, None] * K[:, direct], lower=True, check_finite=False)
        out[direct] = np.diagonal(K)[direct] - (V * V).sum(0)
    return out


# ----------------------------------------------------------------------------- Laplace


def _laplace_psi(a, f, mean, k, m, lik):
    lp = lik.log_lik(f, k, m)[0]
    return 0.5 * a @ (f - mean) - lp.sum()


def _newton_target(f, K, mean, k, m, lik, out):
    """The Newton step's target from latent f (GPML Algorithm 3.1, lines 4–8).

    Returns:
        (log p(y | f) per row, ∇log p, √W, the factor L of I + W^½ K W^½ (in ``out`` if given),
        the new alpha).
    """
    lp, d1, d2, _ = lik.log_lik(f, k, m)
    w = np.maximum(-d2, 0.0)
    sw = np.sqrt(w)
    L = _factor(sw, K, out)
    b = w * (f - mean) + d1
    return lp, d1, sw, L, b - sw * _solve_b(L, sw * (K @ b))


def laplace(K, mean, k, m, lik, warm=None, tol=1e-12, step_tol=1e-10, max_iter=200, ws=None,
            f_start=None) -> Posterior:
    """Laplace approximation: Newton's method for the posterior mode (GPML Algorithm 3.1).

    Args:
        K: (n, n) prior covariance.
        mean: (n,) prior mean.
        k: (n,) successes; m: (n,) trials (binary labels: m = 1, k ∈ {0, 1}).
        lik: a likelihood from ``grasplab.learn.likelihoods``.
        warm: alpha from an earlier call, used if it starts closer than alpha = 0.
        tol: stop when the Newton step would decrease Ψ by less than this (half the squared
            Newton decrement; absolute) ...
        step_tol: ... and would move no entry of alpha by more than this.
        max_iter: Newton steps at most.
        ws: a ``Workspace`` to factorise in (the posterior's factor then lives there).
        f_start: (n,) a guess of the latent mode (e.g. the previous mode moved to first order
            by ``laplace_gradient``'s sensitivities); its Newton step is a third start.

    Returns:
        The ``Posterior`` at the mode, ``warm`` = alpha.
    """
    a = np.zeros_like(mean)
    f = mean.copy()
    psi = _laplace_psi(a, f, mean, k, m, lik)
    if warm is not None and warm.shape == a.shape:
        f_w = K @ warm + mean
        psi_w = _laplace_psi(warm, f_w, mean, k, m, lik)
        if psi_w < psi:
            a, f, psi = warm.copy(), f_w, psi_w
    out = None if ws is None else ws.L
    if f_start is not None:
        # A Newton step needs only f, not alpha: from a good guess of the mode it lands
        # within rounding of it, and the loop below then stops at its first check.
        a_n = _newton_target(f_start, K, mean, k, m, lik, out)[4]
        f_n = K @ a_n + mean
        psi_n = _laplace_psi(a_n, f_n, mean, k, m, lik)
        if psi_n < psi:
            a, f, psi = a_n, f_n, psi_n
    it = 0
    for it in range(1, max_iter + 1):
        lp, d1, sw, L, a_new = _newton_target(f, K, mean, k, m, lik, out)
        da = a_new - a
        Kda = K @ da
        # The gradient of Ψ in f is a − ∇log p and the Newton step in f is K da, so the step
        # would gain ½ (∇log p − a)ᵀ K da. Stopping on that before stepping leaves the factor
        # at the returned f: no refactorisation after the loop.
        if 0.5 * abs((d1 - a) @ Kda) < tol and np.max(np.abs(da)) < step_tol:
            break
        # Newton on a log-concave objective: the full step almost always decreases Ψ;
        # halve it when it does not.
        step = 1.0
        for _ in range(30):
            a_try = a + step * da
            f_try = f + step * Kda
            psi_try = _laplace_psi(a_try, f_try, mean, k, m, lik)
            if psi_try <= psi:
                break
            step *= 0.5
        else:
            break  # no decrease along the Newton direction: f is the mode to rounding
        a, f, psi = a_try, f_try, psi_try
    else:  # out of iterations: factorise at the last f
        lp, _, sw, L, _ = _newton_target(f, K, mean, k, m, lik, out)
    nlml = 0.5 * a @ (f - mean) - lp.sum() + np.log(np.diagonal(L)).sum()
    return Posterior(alpha=a, sqrt_w=sw, chol=L, nlml=float(nlml), warm=a, iterations=it)


def laplace_gradient(post: Posterior, K, U, mean, k, m, lik, ws=None) -> tuple[np.ndarray, float, float, np.ndarray]:
    """Gradient of the Laplace ``nlml`` (GPML Algorithm 5.1, with a constant mean).

    The mode moves with the hyperparameters; the implicit term goes through the third
    derivative of the log likelihood. That movement, d f̂ / dθ = (I + KW)⁻¹ (∂K/∂θ) ∇log p
    (and (I + KW)⁻¹ 1 for the mean), comes out on the way and is returned too: the optimiser
    uses it to predict the mode at its next hyperparameters.

    Returns:
        ((d,) d nlml / d log ℓ, d nlml / d log σ_f, d nlml / d mean,
        (n, d + 2) d f̂ / d(log ℓ_1..d, log σ_f, mean)).
    """
    a, sw, L = post.alpha, post.sqrt_w, post.chol
    f = K @ a + mean
    _, d1, _, d3 = lik.log_lik(f, k, m)
    b_inv = _b_inverse(L, ws)
    sigma_diag = _posterior_diag(K, L, sw, b_inv)
    Z = _z_matrix(b_inv, sw)
    s2 = 0.5 * sigma_diag * d3  # d log q / d f̂ through W(f̂)
    b_ell, b_sf = kernel_matvecs(K, U, d1)
    V = np.column_stack([b_ell, b_sf, np.ones_like(a)])
    s3 = V - K @ (Z @ V)  # (I − K Z) applied to each ∂K/∂θ ∇log p, and to the mean's 1
    tr_aa_ell, tr_aa_sf = kernel_traces_outer(a, K, U)
    tr_z_ell, tr_z_sf = kernel_traces(Z, K, U, overwrite=True)
    g = s2 @ s3
    g_ell = 0.5 * (tr_aa_ell - tr_z_ell) + g[:-2]
    g_sf = 0.5 * (tr_aa_sf - tr_z_sf) + g[-2]
    g_mean = a.sum() + g[-1]
    return -g_ell, -float(g_sf), -float(g_mean), s3


# ----------------------------------------------------------------------------- EP


def _ep_state(K, mean, y, lik, tau, nu, ws=None):
    """Posterior, cavities and nlml for site precisions tau and f-space site means nu."""
    sw = np.sqrt(tau)
    L = _factor(sw, K, None if ws is None else ws.L)
    b_inv = _b_inverse_diag(L, ws) if np.all(tau > _MIN_W) else None
    sigma_diag = _posterior_diag(K, L, sw, b_inv)
    nu_g = nu - tau * mean  # sites on g = f − m, whose prior mean is zero
    Knu = K @ nu_g
    mu_g = Knu - K @ (sw * _solve_b(L, sw * Knu))
    tau_c = 1.0 / sigma_diag - tau
    nu_c = mu_g / sigma_diag - nu_g  # cavity natural mean, g-space
    if np.any(tau_c <= 0):
        return None
    mu_c = nu_c / tau_c + mean
    lz, dlz, d2lz = lik.ep_moments(y, mu_c, 1.0 / tau_c)
    nlml = (
        np.log(np.diag(L)).sum()
        - lz.sum()
        - 0.5 * nu_g @ mu_g
        - 0.5 * nu_c @ ((tau / tau_c * nu_c - 2.0 * nu_g) / (tau + tau_c))
        + 0.5 * (nu_g**2 / (tau_c + tau)).sum()
        - 0.5 * np.log1p(tau / tau_c).sum()
    )
    return sw, L, nu_g, tau_c, mu_c, dlz, d2lz, float(nlml)


def ep(K, mean, y, lik, warm=None, tol=1e-10, max_sweeps=500, ws=None) -> Posterior:
    """Expectation propagation with parallel site updates (GPML Algorithm 3.5 fixed point).

    Args:
        K: (n, n) prior covariance.
        mean: (n,) prior mean.
        y: (n,) labels ±1.
        lik: a likelihood with ``ep_moments``.
        warm: (tau, nu) sites from an earlier call, used if their nlml beats zero sites.
        tol: stop when no site parameter changes by more than this, relative to 1 + its size
            (an absolute 1e-10 is below rounding for sites of tens at a few thousand rows).
        max_sweeps: sweeps at most.
        ws: a ``Workspace`` to factorise in (the posterior's factor then lives there).

    Returns:
        The ``Posterior``; ``warm`` = (tau, nu).
    """
    n = y.shape[0]
    state = None
    if warm is not None and warm[0].shape == (n,):
        tau, nu = warm[0].copy(), warm[1].copy()
        state = _ep_state(K, mean, y, lik, tau, nu, ws)
    if state is None:  # no warm start, or it is invalid at these hyperparameters
        tau = np.zeros(n)
        nu = np.zeros(n)
        state = _ep_state(K, mean, y, lik, tau, nu, ws)
    damping = 1.0
    sweep = 0
    for sweep in range(1, max_sweeps + 1):
        sw, L, nu_g, tau_c, mu_c, dlz, d2lz, nlml = state
        denom = 1.0 + d2lz / tau_c
        tau_new = np.maximum(-d2lz / denom, 0.0)
        nu_new = (dlz - mu_c * d2lz) / denom
        change = max(np.max(np.abs(tau_new - tau) / (1.0 + np.abs(tau))),
                     np.max(np.abs(nu_new - nu) / (1.0 + np.abs(nu))))
        if change < tol:
            break
        if sweep == max_sweeps:
            raise LearnError(f"EP did not converge in {max_sweeps} sweeps (last site change {change:.3g})")
        while True:
            tau_try = tau + damping * (tau_new - tau)
            nu_try = nu + damping * (nu_new - nu)
            state_try = _ep_state(K, mean, y, lik, tau_try, nu_try, ws)
            if state_try is not None:
                break
            # A parallel step can overshoot into negative cavity precision: damp it.
            damping *= 0.5
            if damping < 1e-6:
                raise LearnError("EP did not converge: cavity variances stayed negative under damping")
        tau, nu, state = tau_try, nu_try, state_try
        if sweep > 50 and damping > 0.5:
            damping = 0.5  # slow oscillation between two states: damped sweeps settle it
    sw, L, nu_g, _, _, _, _, nlml = state
    alpha = nu_g - sw * _solve_b(L, sw * (K @ nu_g))
    return Posterior(alpha=alpha, sqrt_w=sw, chol=L, nlml=nlml, warm=(tau, nu), iterations=sweep)


def ep_gradient(post: Posterior, K, U, ws=None) -> tuple[np.ndarray, float, float]:
    """Gradient of the EP ``nlml`` at the fixed point (GPML Algorithm 5.2, constant mean).

    Returns:
        ((d,) d nlml / d log ℓ, d nlml / d log σ_f, d nlml / d mean).
    """
    Z = _z_matrix(_b_inverse(post.chol, ws), post.sqrt_w)
    b = post.alpha
    tr_bb_ell, tr_bb_sf = kernel_traces_outer(b, K, U)
    tr_z_ell, tr_z_sf = kernel_traces(Z, K, U, overwrite=True)
    return -0.5 * (tr_bb_ell - tr_z_ell), -0.5 * float(tr_bb_sf - tr_z_sf), -float(b.sum())
