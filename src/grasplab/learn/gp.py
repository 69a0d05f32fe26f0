"""Gaussian-process classification of grasps (goins-2016 §3.5), scikit-learn compatible.

``GPClassifier`` is binary GP classification with a squared-exponential ARD covariance
k(x, z) = σ_f² exp(−½ Σ_i (x_i − z_i)² / ℓ_i²), a constant (or zero) prior mean, a probit or
logistic likelihood and Laplace or EP inference. Hyperparameters (log ℓ, log σ_f and the
mean) are fitted by L-BFGS-B on the approximate negative log marginal likelihood with analytic
gradients. At fixed hyperparameters it reproduces the GPML toolbox v4.2 (the reference the
seed study used); tests compare with GPML's own numbers.

``BinomialGPClassifier`` fits the same GP to successes out of trials (all shake trials of a
grasp, not only its good/bad label) and predicts the probability that a grasp's success rate
is at least the good threshold.
"""

import numpy as np
from scipy.optimize import minimize
from scipy.special import ndtr
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.utils.multiclass import check_classification_targets, type_of_target
from sklearn.utils.validation import check_is_fitted, validate_data
from threadpoolctl import ThreadpoolController

from grasplab.errors import LearnError
from grasplab.learn.gp_inference import (
    Posterior,
    Workspace,
    ep,
    ep_gradient,
    laplace,
    laplace_gradient,
    scaled_inputs,
    se_kernel,
)
from grasplab.learn.likelihoods import LIKELIHOODS
from grasplab.util import check_fraction

#: Box for the optimiser in log space (ℓ and σ_f from e^-7 ≈ 1e-3 to e^7 ≈ 1e3) and for the
#: constant mean; keeps a flat likelihood from sending a hyperparameter to infinity.
LOG_BOUNDS = (-7.0, 7.0)
MEAN_BOUNDS = (-10.0, 10.0)
#: Correction pairs L-BFGS-B keeps: at least the count of hyperparameters of a typical fit
#: (d + 2 for d ≤ 18), so that it is full BFGS there; the default 10 cost 10 % more
#: evaluations per fit on 11 hyperparameters.
_LBFGS_MEMORY = 20

INFERENCES = ("ep", "laplace")

#: Below this many training rows BLAS runs on one thread: factorisations this small gain
#: little from threads and slow down many-fold when the cores are shared (parallelism then
#: comes from fitting splits in separate processes).
SINGLE_THREAD_ROWS = 1000


#: Made once: ``threadpool_limits`` rescans the loaded libraries on every call (4-6 ms, as much as
#: a whole prediction of a few rows).
_THREADPOOLS = ThreadpoolController()


def _blas_threads(n_rows: int):
    return _THREADPOOLS.limit(limits=1 if n_rows < SINGLE_THREAD_ROWS else None, user_api="blas")


class _GPBase:
    """Shared state and hyperparameter fitting of the GP classifiers (a mixin: it comes before
    ``ClassifierMixin`` so that its tags refine the classifier tags)."""

    def _set_params(self, params: dict) -> None:
        """Store ``__init__``'s arguments as given, under their own names (scikit-learn's contract:
        no logic in ``__init__``; ``get_params`` reads the names from each class's signature)."""
        for name, value in params.items():
            if name != "self":
                setattr(self, name, value)

    def _check_params(self, n_features: int) -> None:
        if self.inference not in INFERENCES:
            raise LearnError(f"inference must be one of {INFERENCES}, got {self.inference!r}")
        if self.likelihood not in LIKELIHOODS:
            raise LearnError(f"likelihood must be one of {tuple(LIKELIHOODS)}, got {self.likelihood!r}")
        ell = np.atleast_1d(np.asarray(1.0 if self.length_scale is None else self.length_scale, dtype=float))
        if ell.ndim != 1 or ell.size not in (1, n_features):
            raise LearnError(f"length_scale must be a scalar or have one value per feature ({n_features}), got shape {ell.shape}")
        if np.any(~np.isfinite(ell)) or np.any(ell <= 0):
            raise LearnError(f"length_scale must be positive and finite, got {ell}")
        sf = 1.0 if self.signal_std is None else float(self.signal_std)
        if not np.isfinite(sf) or sf <= 0:
            raise LearnError(f"signal_std must be positive and finite, got {self.signal_std}")
        if self.mean is not None and not np.isfinite(self.mean):
            raise LearnError(f"mean must be finite, got {self.mean}")

    def _initial(self, n_features: int) -> tuple[np.ndarray, float, float]:
        ell = np.asarray(1.0 if self.length_scale is None else self.length_scale, dtype=float)
        ard = getattr(self, "ard", True)
        if ell.ndim == 0:
            ell = np.full(n_features if ard else 1, float(ell))
        elif not ard:
            raise LearnError("ard=False takes a scalar length_scale")
        sf = 1.0 if self.signal_std is None else float(self.signal_std)
        mean = 0.0 if self.mean is None else float(self.mean)
        return ell, sf, mean

    # The inference-specific part: subclasses give the targets each inference needs.
    def _infer(self, K, mean_vec, warm, tight, ws, f_start) -> Posterior:
        # Inside the optimiser a looser inner tolerance is enough (the outer fit stops at
        # gtol anyway); the final posterior is always converged tightly.
        lik = LIKELIHOODS[self.likelihood]
        if self.inference == "laplace":
            return laplace(K, mean_vec, self._k, self._m, lik, warm=warm, tol=1e-14 if tight else 1e-10,
                           step_tol=1e-10 if tight else np.inf, ws=ws, f_start=f_start)
        return ep(K, mean_vec, self._y_pm, lik, warm=warm, tol=1e-10 if tight else 1e-5, ws=ws)

    def _gradient(self, post, K, U, mean_vec, ws):
        """(d nlml / d log ℓ, d / d log σ_f, d / d mean, d f̂ / dθ or None)."""
        if self.inference == "laplace":
            return laplace_gradient(post, K, U, mean_vec, self._k, self._m, LIKELIHOODS[self.likelihood], ws)
        return (*ep_gradient(post, K, U, ws), None)

    def _posterior(self, X, ell, sf, mean, warm=None) -> Posterior:
        """The tightly converged posterior at (ℓ, σ_f, mean), in fresh arrays (no gradient)."""
        U = scaled_inputs(X, np.broadcast_to(ell, (X.shape[1],)))
        return self._infer(se_kernel(U, U, sf * sf), np.full(X.shape[0], mean), warm, True, None, None)

    def _nlml_and_grad(self, X, ell, sf, mean, warm=None, tight=True, ws=None, f_start=None):
        """nlml at (ℓ, σ_f, mean), its gradient in (log ℓ, log σ_f, mean), and the latent mode's
        first-order movement with those (Laplace; None for EP), as (post, grad, mode, dmode).

        With a ``Workspace`` the returned posterior lives in its buffers (optimiser use only).
        """
        ell_full = np.broadcast_to(ell, (X.shape[1],))
        U = scaled_inputs(X, ell_full)
        K = se_kernel(U, U, sf * sf, out=None if ws is None else ws.K)
        mean_vec = np.full(X.shape[0], mean)
        post = self._infer(K, mean_vec, warm, tight, ws, f_start)
        g_ell, g_sf, g_mean, dmode = self._gradient(post, K, U, mean_vec, ws)
        if ell.size == 1:
            g_ell = np.array([g_ell.sum()])
            if dmode is not None:
                dmode = np.column_stack([dmode[:, :-2].sum(1), dmode[:, -2:]])
        mode = None if dmode is None else K @ post.alpha + mean_vec
        return post, np.concatenate([g_ell, [g_sf, g_mean]]), mode, dmode

    def _fit_hyperparameters(self, X):
        n_features = X.shape[1]
        self._check_params(n_features)
        ell0, sf0, mean0 = self._initial(n_features)
        if self.inference == "ep" and self.likelihood not in ("probit", "logit"):
            raise LearnError(f"EP supports probit and logit likelihoods, got {self.likelihood!r}")
        fit_mean = bool(self.fit_mean)
        n_ell = ell0.size
        self._n_evaluations = 0
        self.n_iter_ = 0
        if not self.optimize:
            return ell0, sf0, mean0, self._posterior(X, ell0, sf0, mean0)
        if self.length_scale is None:
            # Start from length-scales of the data's spread times √d, so that a typical pair
            # of points is about one length-scale apart: from ℓ = 1 in many dimensions the
            # kernel is nearly diagonal and the likelihood surface flat.
            spread = X.std(axis=0)
            spread[spread <= 0] = 1.0
            ell0 = spread * np.sqrt(n_features) if ell0.size == n_features else np.array([np.sqrt(n_features) * spread.mean()])

        cache = {"warm": None}
        ws = Workspace(X.shape[0])
        # L-BFGS-B sees nlml per training row: its first step is the raw gradient, which on the
        # total nlml (gradients of tens) flies to the bounds and wastes an evaluation. The
        # gradient tolerance is scaled alike, so the stopping rule is unchanged.
        n_rows = X.shape[0]

        def unpack(theta):
            ell = np.exp(theta[:n_ell])
            sf = float(np.exp(theta[n_ell]))
            mean = float(theta[n_ell + 1]) if fit_mean else mean0
            return ell, sf, mean

        def objective(theta):
            ell, sf, mean = unpack(theta)
            self._n_evaluations += 1
            f_start = None
            if cache.get("mode") is not None:
                # The previous mode moved to first order in θ: Newton then needs one step.
                step = theta - cache["theta"]
                dmode = cache["dmode"] if fit_mean else cache["dmode"][:, :-1]
                f_start = cache["mode"] + dmode @ step
            try:
                post, grad, mode, dmode = self._nlml_and_grad(X, ell, sf, mean, cache["warm"], tight=False,
                                                              ws=ws, f_start=f_start)
            except LearnError:
                return np.inf, np.zeros_like(theta)
            cache.update(warm=post.warm, theta=theta.copy(), mode=mode, dmode=dmode)
            return post.nlml / n_rows, (grad if fit_mean else grad[:-1]) / n_rows

        starts = [np.concatenate([np.log(ell0), [np.log(sf0)], [mean0] if fit_mean else []])]
        rng = np.random.default_rng(self.random_state)
        for _ in range(int(self.n_restarts)):
            starts.append(
                np.concatenate(
                    [rng.uniform(-1.5, 1.5, n_ell), rng.uniform(-1.0, 2.0, 1), rng.uniform(-1.0, 1.0, 1) if fit_mean else []]
                )
            )
        bounds = [LOG_BOUNDS] * (n_ell + 1) + ([MEAN_BOUNDS] if fit_mean else [])
        best = None
        for start in starts:
            cache.clear()
            cache["warm"] = None
            res = minimize(objective, start, jac=True, method="L-BFGS-B", bounds=bounds,
                           options={"maxiter": int(self.max_iter), "gtol": 1e-5 / n_rows, "ftol": float(self.tol),
                                    "maxcor": _LBFGS_MEMORY})
            self.n_iter_ += int(res.nit)
            if np.isfinite(res.fun) and (best is None or res.fun < best.fun):
                best = res
        if best is None:
            raise LearnError("GP hyperparameter fit failed from every start (non-finite marginal likelihood)")
        ell, sf, mean = unpack(best.x)
        return ell, sf, mean, self._posterior(X, ell, sf, mean, cache["warm"])

    def _store(self, X, ell, sf, mean, post):
        self.X_train_ = X
        self.length_scale_ = np.broadcast_to(ell, (X.shape[1],)).copy()
        self.signal_std_ = float(sf)
        self.mean_ = float(mean)
        self.log_marginal_likelihood_ = -float(post.nlml)
        self.posterior_ = post

    def predict_latent(self, X):
        """Latent predictive mean and variance of f at X.

        Args:
            X: (m, d) inputs.

        Returns:
            ((m,) mean, (m,) variance).
        """
        check_is_fitted(self, "posterior_")
        X = validate_data(self, X, reset=False, dtype=np.float64)
        U = scaled_inputs(X, self.length_scale_)
        Ut = scaled_inputs(self.X_train_, self.length_scale_)
        Ks = se_kernel(U, Ut, self.signal_std_**2)
        kss = np.full(X.shape[0], self.signal_std_**2)
        with _blas_threads(self.X_train_.shape[0]):
            return self.posterior_.latent(Ks, kss, np.full(X.shape[0], self.mean_))

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.classifier_tags.multi_class = False
        return tags


class GPClassifier(_GPBase, ClassifierMixin, BaseEstimator):
    """Binary GP classifier, SE-ARD covariance, probit/logit likelihood, Laplace/EP inference.

    Args:
        inference: "ep" (expectation propagation) or "laplace".
        likelihood: "probit" (cumulative Gaussian) or "logit" (logistic).
        length_scale: ℓ, a scalar or one value per feature; the start of the fit, or the value
            used when ``optimize=False``. None → 1.
        signal_std: σ_f, the covariance's standard deviation. None → 1.
        mean: the constant prior mean. None → 0.
        optimize: fit the hyperparameters by maximising the approximate log marginal
            likelihood; False uses the given values as they are.
        fit_mean: with ``optimize``, fit the constant mean too (else it stays fixed; 0 = the
            zero-mean GP).
        random_state: seed of the random restarts (only used when ``n_restarts > 0``).
        ard: one length-scale per feature (automatic relevance determination); False shares one.
        n_restarts: extra optimiser starts drawn at random, besides the one at the given values.
        max_iter: L-BFGS-B iterations per start.
        tol: stop the fit when an iteration lowers the negative log marginal likelihood by less
            than this fraction (L-BFGS-B's ftol); 1e-7 leaves it within ~1e-3 of the optimum.

    Attributes (after ``fit``):
        length_scale_: (d,) fitted ℓ. signal_std_: fitted σ_f. mean_: fitted constant mean.
        log_marginal_likelihood_: the approximate log marginal likelihood at the fit.
        classes_: (2,) the class labels; ``classes_[1]`` is the positive ("good") class.
        y_train_: (n,) the training labels as given (``X_train_``'s rows).
    """

    def __init__(self, inference="ep", likelihood="probit", length_scale=None, signal_std=None, mean=None,
                 optimize=True, fit_mean=True, random_state=None, ard=True, n_restarts=0, max_iter=200, tol=1e-7):
        self._set_params(locals())

    def fit(self, X, y):
        """Fit the GP to binary labels.

        Args:
            X: (n, d) inputs.
            y: (n,) labels: 0/1, ±1, or any two class labels (the larger sorts as positive).

        Returns:
            self.
        """
        X, y = validate_data(self, X, y, dtype=np.float64)
        check_classification_targets(y)
        self.classes_, codes = np.unique(y, return_inverse=True)
        if self.classes_.shape[0] == 1:
            raise ValueError(f"GPClassifier needs good and bad examples; y holds 1 class ({self.classes_[0]!r})")
        if self.classes_.shape[0] > 2:
            raise ValueError(
                "Only binary classification is supported. The type of the target is "
                f"{type_of_target(y)}. (GPClassifier got {self.classes_.shape[0]} classes.)"
            )
        self._y_pm = 2.0 * codes - 1.0
        self._k = codes.astype(float)
        self._m = np.ones_like(self._k)
        with _blas_threads(X.shape[0]):
            ell, sf, mean, post = self._fit_hyperparameters(X)
        self._store(X, ell, sf, mean, post)
        self.y_train_ = y.copy()
        return self

    def decision_function(self, X):
        """(m,) the predictive probability on the link scale: link(p(positive | x)).

        For the probit likelihood this is μ / sqrt(1 + σ²). It is > 0 exactly where p > 0.5
        and ranks test points as ``predict_proba`` does (the latent mean alone does not: the
        probability also depends on the latent variance).
        """
        mu, var = self.predict_latent(X)
        if self.likelihood == "probit":
            return mu / np.sqrt(1.0 + var)
        p = np.clip(LIKELIHOODS[self.likelihood].predict(mu, var), 1e-300, 1.0 - 1e-16)
        return np.log(p) - np.log1p(-p)

    def predict_proba(self, X):
        """(m, 2) class probabilities, columns in ``classes_`` order."""
        mu, var = self.predict_latent(X)
        p = LIKELIHOODS[self.likelihood].predict(mu, var)
        return np.column_stack([1.0 - p, p])

    def predict(self, X):
        """(m,) the more probable class."""
        p = self.predict_proba(X)[:, 1]
        return self.classes_[(p > 0.5).astype(int)]


class BinomialGPClassifier(_GPBase, ClassifierMixin, BaseEstimator):
    """GP on successes out of trials, deciding good (success rate ≥ threshold) or bad.

    The latent f(x) sets the per-trial success probability p(x) = link⁻¹(f(x)); each grasp's
    successes are Binomial(trials, p(x)). Inference is Laplace. The probability that a grasp is
    good is P(p(x) ≥ threshold) = Φ((μ − link(threshold)) / σ) under the latent posterior
    N(μ, σ²), so ``predict_proba`` answers the same question as ``GPClassifier`` while learning
    from every trial.

    Args:
        threshold: success rate at or above which a grasp is good.
        likelihood: "logit" or "probit" link.
        length_scale, signal_std, mean, optimize, fit_mean, random_state, ard, n_restarts,
        max_iter, tol: as for ``GPClassifier``.

    ``fit(X, successes, trials)`` takes (n,) counts; ``trials`` may be a scalar.
    """

    inference = "laplace"

    def __init__(self, threshold=0.8, likelihood="logit", length_scale=None, signal_std=None, mean=None,
                 optimize=True, fit_mean=True, random_state=None, ard=True, n_restarts=0, max_iter=200, tol=1e-7):
        self._set_params(locals())

    def fit(self, X, successes, trials=None):
        """Fit to successes out of trials.

        Args:
            X: (n, d) inputs.
            successes: (n,) successes per row, 0 ≤ successes ≤ trials.
            trials: (n,) trials per row, or a scalar; None means successes are 0/1 labels.

        Returns:
            self.
        """
        check_fraction(self.threshold, "BinomialGPClassifier.threshold", error=LearnError)
        X, k = validate_data(self, X, successes, dtype=np.float64, y_numeric=True)
        m = np.ones_like(k) if trials is None else np.broadcast_to(np.asarray(trials, dtype=float), k.shape).copy()
        bad = (m < 1) | (k < 0) | (k > m) | (k != np.round(k)) | (m != np.round(m))
        if np.any(bad):
            rows = np.flatnonzero(bad)[:5]
            raise LearnError(f"successes must be integers in [0, trials] with trials >= 1; bad rows (0-based): {rows.tolist()}")
        self._k, self._m = k, m
        self.classes_ = np.array([0, 1])
        with _blas_threads(X.shape[0]):
            ell, sf, mean, post = self._fit_hyperparameters(X)
        self._store(X, ell, sf, mean, post)
        return self

    def predict_rate(self, X):
        """(m,) expected per-trial success probability ∫ link⁻¹(f) N(f | μ, σ²) df."""
        mu, var = self.predict_latent(X)
        return LIKELIHOODS[self.likelihood].predict(mu, var)

    def decision_function(self, X):
        """(m,) standardised margin (μ − link(threshold)) / σ; > 0 ⇔ P(good) > 0.5."""
        mu, var = self.predict_latent(X)
        cut = LIKELIHOODS[self.likelihood].link(float(self.threshold))
        return (mu - cut) / np.sqrt(np.maximum(var, 1e-300))

    def predict_proba(self, X):
        """(m, 2): columns P(rate < threshold), P(rate ≥ threshold)."""
        p = ndtr(self.decision_function(X))
        return np.column_stack([1.0 - p, p])

    def predict(self, X):
        """(m,) 1 where the grasp is more likely good than bad."""
        return (self.predict_proba(X)[:, 1] > 0.5).astype(int)
