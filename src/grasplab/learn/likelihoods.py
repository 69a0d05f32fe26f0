"""Binary-classification likelihoods for the GP classifier: probit and logistic.

Each likelihood gives what its inference method needs, vectorised over n sites:

- ``log_lik(f, k, m)``: log p(k successes of m trials | f) and its first three derivatives in
  f (Laplace). A binary label y = ±1 is the case m = 1, k = (y + 1) / 2, so the same code
  serves the binary and the binomial (successes-out-of-trials) likelihood.
- ``ep_moments(y, mu, s2)``: log Z = log ∫ p(y | f) N(f | mu, s2) df and its first two
  derivatives in mu (EP), for y = ±1.
- ``predict(mu, s2)``: p(y = +1 | x*) = ∫ p(+1 | f) N(f | mu, s2) df.

The logistic Gaussian integral has no closed form. Like the GPML toolbox (Rasmussen &
Nickisch, likLogistic), it is approximated by a mixture of five cumulative Gaussians,
σ(t) ≈ Σ c_i Φ(λ_i t), blended into the analytic exponential tail where |mu| is large; the
coefficients are GPML's published ones, so that the predictions equal the reference's.
"""

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from scipy.special import expit, gammaln, log_ndtr, ndtri

_LOG_SQRT_2PI = 0.5 * np.log(2.0 * np.pi)


def _inv_mills(z: np.ndarray) -> np.ndarray:
    """r(z) = N(z) / Φ(z), stable for very negative z."""
    return np.exp(-0.5 * z * z - _LOG_SQRT_2PI - log_ndtr(z))


def _log_sigmoid(t: np.ndarray) -> np.ndarray:
    """log σ(t) = -log(1 + exp(-t)), stable for both signs."""
    return -np.logaddexp(0.0, -t)


def _sigmoid(t: np.ndarray) -> np.ndarray:
    return np.exp(_log_sigmoid(t))


def _log_binom(k: np.ndarray, m: np.ndarray) -> np.ndarray:
    return gammaln(m + 1.0) - gammaln(k + 1.0) - gammaln(m - k + 1.0)


class Likelihood(Protocol):
    """What the inference methods ask of a likelihood, vectorised over n sites."""

    name: str

    def log_lik(self, f: np.ndarray, k: np.ndarray, m: np.ndarray):
        """log p(k of m | f) = log C(m, k) + k log p(+1 | f) + (m − k) log p(−1 | f), with derivatives.

        Args:
            f: (n,) latent values.
            k: (n,) successes, 0 ≤ k ≤ m.
            m: (n,) trials (1 for a binary label).

        Returns:
            (lp, d1, d2, d3): each (n,), the log-likelihood and its first three f-derivatives.
        """

    def ep_moments(self, y: np.ndarray, mu: np.ndarray, s2: np.ndarray):
        """(log Z, d log Z / d mu, d² log Z / d mu²), each (n,), of Z = ∫ p(y | f) N(f | mu, s2) df, y = ±1."""

    def predict(self, mu: np.ndarray, s2: np.ndarray) -> np.ndarray:
        """(n,) p(y = +1) = ∫ p(+1 | f) N(f | mu, s2) df."""

    def link(self, p: float) -> float:
        """The latent value whose likelihood of success is p."""


@dataclass(frozen=True)
class Probit:
    """Cumulative-Gaussian likelihood p(y | f) = Φ(y f) (GPML ``likErf``)."""

    name: str = "probit"

    def log_lik(self, f: np.ndarray, k: np.ndarray, m: np.ndarray):
        """``Likelihood.log_lik`` with p(±1 | f) = Φ(±f), through the inverse Mills ratio."""
        lp = _log_binom(k, m)
        d1 = np.zeros_like(f)
        d2 = np.zeros_like(f)
        d3 = np.zeros_like(f)
        for y, count in ((1.0, k), (-1.0, m - k)):
            z = y * f
            r = _inv_mills(z)
            lp = lp + count * log_ndtr(z)
            d1 = d1 + count * y * r
            d2 = d2 - count * r * (z + r)
            d3 = d3 + count * y * r * ((z + r) * (z + 2.0 * r) - 1.0)
        return lp, d1, d2, d3

    def ep_moments(self, y: np.ndarray, mu: np.ndarray, s2: np.ndarray):
        """Exact probit moments: log Z = log Φ(y mu / sqrt(1 + s2)) and its mu-derivatives."""
        scale = np.sqrt(1.0 + s2)
        z = y * mu / scale
        r = _inv_mills(z)
        return log_ndtr(z), y * r / scale, -r * (z + r) / (1.0 + s2)

    def predict(self, mu: np.ndarray, s2: np.ndarray) -> np.ndarray:
        """p(y = +1) = Φ(mu / sqrt(1 + s2)), exact."""
        return np.exp(log_ndtr(mu / np.sqrt(1.0 + s2)))

    def link(self, p: float) -> float:
        """The latent value whose likelihood of success is p: Φ⁻¹(p)."""
        return float(ndtri(p))


# GPML's scale-mixture coefficients: σ(t) ≈ 1/2 + Σ_i (c_i / 2) erf(λ_i t / √2).
_MIX_LAMBDA = np.sqrt(2.0) * np.array([0.44, 0.41, 0.40, 0.39, 0.36])
_MIX_C = np.array(
    [1.146480988574439e02, -1.508871030070582e03, 2.676085036831241e03, -1.356294962039222e03, 7.543285642111850e01]
)


@dataclass(frozen=True)
class Logit:
    """Logistic likelihood p(y | f) = σ(y f) (GPML ``likLogistic``)."""

    name: str = "logit"

    def log_lik(self, f: np.ndarray, k: np.ndarray, m: np.ndarray):
        """``Likelihood.log_lik`` with p(±1 | f) = σ(±f): derivatives k − m p, −m p q, −m p q (1 − 2p)."""
        p = _sigmoid(f)
        lp = _log_binom(k, m) + k * _log_sigmoid(f) + (m - k) * _log_sigmoid(-f)
        pq = p * (1.0 - p)
        return lp, k - m * p, -m * pq, -m * pq * (1.0 - 2.0 * p)

    def ep_moments(self, y: np.ndarray, mu: np.ndarray, s2: np.ndarray):
        """log ∫ σ(y f) N(f | mu, s2) df by GPML's erf mixture with analytic tails."""
        lam = _MIX_LAMBDA[None, :]
        mu_c = mu[:, None] * lam
        s2_c = s2[:, None] * lam**2
        yc = y[:, None]
        lz_c, dlz_c, d2lz_c = Probit().ep_moments(yc, mu_c, s2_c)
        shift = lz_c.max(axis=1, keepdims=True)
        wts = np.exp(lz_c - shift) * _MIX_C[None, :]
        total = wts.sum(axis=1)
        lz = np.log(total) + shift[:, 0]
        dlz = (wts * dlz_c * lam).sum(axis=1) / total
        d2lz = (wts * (dlz_c**2 + d2lz_c) * lam**2).sum(axis=1) / total - dlz**2
        # The mixture decays quadratically in the tails where the truth decays linearly;
        # blend into the analytic tail there (GPML's empirical switch at |mu| ≈ 0.98 s2 + 4).
        blend = expit(10.0 * (np.abs(mu) - 196.0 / 200.0 * s2 - 4.0))
        lz_tail = np.minimum(s2 / 2.0 - np.abs(mu), -0.1)
        dlz_tail = -np.sign(mu)
        agree = y * mu > 0
        lz_tail = np.where(agree, np.log1p(-np.exp(lz_tail)), lz_tail)
        dlz_tail = np.where(agree, 0.0, dlz_tail)
        lz = (1.0 - blend) * lz + blend * lz_tail
        dlz = (1.0 - blend) * dlz + blend * dlz_tail
        d2lz = (1.0 - blend) * d2lz
        return lz, dlz, d2lz

    def predict(self, mu: np.ndarray, s2: np.ndarray) -> np.ndarray:
        """p(y = +1) by the same approximation as ``ep_moments`` (as GPML predicts)."""
        mu = np.asarray(mu, dtype=float)
        s2 = np.asarray(s2, dtype=float)
        exact = s2 <= np.finfo(float).eps
        lz, _, _ = self.ep_moments(np.ones_like(mu), mu, np.where(exact, 1.0, s2))
        return np.where(exact, _sigmoid(mu), np.exp(lz))

    def link(self, p: float) -> float:
        """The latent value whose likelihood of success is p: log(p / (1 − p))."""
        return float(np.log(p / (1.0 - p)))


LIKELIHOODS: dict[str, Likelihood] = {"probit": Probit(), "logit": Logit()}
