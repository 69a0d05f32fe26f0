"""GPClassifier: agreement with the GPML toolbox and scikit-learn, gradients, estimator contract."""

import json
from pathlib import Path

import numpy as np
import pytest
from sklearn.gaussian_process import GaussianProcessClassifier
from sklearn.gaussian_process.kernels import RBF, ConstantKernel
from sklearn.utils.estimator_checks import parametrize_with_checks

from grasplab.errors import LearnError
from grasplab.learn.gp import BinomialGPClassifier, GPClassifier

GPML = Path(__file__).resolve().parents[3] / "shared" / "fixtures" / "gpml"
needs_gpml = pytest.mark.skipif(not (GPML / "dataA.json").exists(), reason=f"GPML fixtures not found at {GPML}")

# Tolerances the issue sets against GPML: 1e-6 for Laplace, 1e-4 for EP.
TOL = {"laplace": 1e-6, "ep": 1e-4}
GPML_NAMES = {("laplace", "probit"): "infLaplace_likErf", ("laplace", "logit"): "infLaplace_likLogistic",
              ("ep", "probit"): "infEP_likErf", ("ep", "logit"): "infEP_likLogistic"}


def _gpml_data():
    d = json.loads((GPML / "dataA.json").read_text())
    return np.array(d["X_train"]), np.array(d["y_train"]), np.array(d["X_test"])


@needs_gpml
@pytest.mark.parametrize("inference,likelihood", list(GPML_NAMES))
def test_matches_gpml_at_fixed_hyperparameters(inference, likelihood):
    X, y, Xs = _gpml_data()
    ref = json.loads((GPML / f"fixed_A_{GPML_NAMES[inference, likelihood]}.json").read_text())
    gp = GPClassifier(inference=inference, likelihood=likelihood, length_scale=ref["hyp"]["ell"],
                      signal_std=ref["hyp"]["sf"], optimize=False).fit(X, y)
    mu, var = gp.predict_latent(Xs)
    tol = TOL[inference]
    assert -gp.log_marginal_likelihood_ == pytest.approx(ref["nlZ"], abs=tol)
    np.testing.assert_allclose(mu, ref["fmu"], atol=tol)
    np.testing.assert_allclose(var, ref["fs2"], atol=tol)
    np.testing.assert_allclose(gp.predict_proba(Xs)[:, 1], ref["p"], atol=tol)
    # The gradient GPML reports agrees too (EP-logistic excepted: GPML's own gradient is
    # ~2e-4 off finite differences there, see the fixture README).
    if (inference, likelihood) != ("ep", "logit"):
        _, grad = gp._nlml_and_grad(X, gp.length_scale_, gp.signal_std_, gp.mean_)[:2]
        np.testing.assert_allclose(grad[:-1], ref["dnlZ_cov"], atol=1e-6)


@needs_gpml
@pytest.mark.parametrize("name,inference,likelihood,fit_mean", [
    ("opt_A_infEP_likErf", "ep", "probit", True),
    ("opt_A_infLaplace_likLogistic", "laplace", "logit", False),
])
def test_hyperparameter_fit_reaches_gpml_optimum(name, inference, likelihood, fit_mean):
    X, y, Xs = _gpml_data()
    ref = json.loads((GPML / f"{name}.json").read_text())
    gp = GPClassifier(inference=inference, likelihood=likelihood, fit_mean=fit_mean, length_scale=1.0,
                      tol=1e-12).fit(X, y)
    # Our optimum may be a hair lower than GPML's (it stops at its own tolerance).
    assert -gp.log_marginal_likelihood_ == pytest.approx(ref["nlZ"], abs=1e-5)
    np.testing.assert_allclose(gp.length_scale_, ref["hyp_natural"]["ell"], rtol=1e-3)
    assert gp.signal_std_ == pytest.approx(ref["hyp_natural"]["sf"], rel=1e-3)
    if fit_mean:
        assert gp.mean_ == pytest.approx(ref["hyp_natural"]["mean_const"], abs=1e-3)
    np.testing.assert_allclose(gp.predict_proba(Xs)[:, 1], ref["p"], atol=1e-4)


def _toy(n=40, d=3, seed=0):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, d))
    f = np.sin(2 * X[:, 0]) + X[:, 1] * X[:, 2]
    y = (rng.random(n) < 1 / (1 + np.exp(-3 * f))).astype(int)
    return X, y


def _fd_check(est, X, target, theta, fit_args=(), rtol=1e-5, atol=1e-6):
    """Compare the analytic nlml gradient with central differences in (log ℓ, log σ_f, mean)."""
    est.set_params(optimize=False)
    est.fit(X, *target, *fit_args) if isinstance(target, tuple) else est.fit(X, target)
    d = X.shape[1]

    def nlml(t):
        post, grad = est._nlml_and_grad(X, np.exp(t[:d]), float(np.exp(t[d])), float(t[d + 1]))[:2]
        return post.nlml, grad

    _, grad = nlml(theta)
    h = 1e-4  # small enough for truncation error, large against inner-solver jitter
    fd = np.array([(nlml(theta + h * e)[0] - nlml(theta - h * e)[0]) / (2 * h) for e in np.eye(theta.size)])
    np.testing.assert_allclose(grad, fd, rtol=rtol, atol=atol)


@pytest.mark.parametrize("inference,likelihood", list(GPML_NAMES))
def test_gradient_matches_finite_differences(inference, likelihood):
    X, y = _toy()
    theta = np.array([0.3, -0.2, 0.5, 0.4, -0.7])
    # EP with the logistic likelihood: the erf-mixture's tail blending makes moments and
    # log Z slightly inconsistent (as in GPML), so its gradient is only good to ~1e-3.
    tol = 2e-3 if (inference, likelihood) == ("ep", "logit") else 1e-5
    _fd_check(GPClassifier(inference=inference, likelihood=likelihood), X, y, theta, rtol=tol, atol=tol)


@pytest.mark.parametrize("likelihood", ["probit", "logit"])
def test_binomial_gradient_matches_finite_differences(likelihood):
    X, _ = _toy(n=30)
    rng = np.random.default_rng(1)
    trials = rng.integers(1, 11, size=30)
    successes = rng.binomial(trials, 0.6)
    theta = np.array([0.1, 0.2, -0.3, 0.2, 0.5])
    est = BinomialGPClassifier(likelihood=likelihood)
    _fd_check(est, X, (successes, trials), theta)


def test_binomial_with_one_trial_equals_binary_laplace():
    X, y = _toy()
    kw = dict(length_scale=[1.2, 0.8, 1.5], signal_std=1.3, mean=0.2, optimize=False)
    a = GPClassifier(inference="laplace", likelihood="logit", **kw).fit(X, y)
    b = BinomialGPClassifier(likelihood="logit", **kw).fit(X, y, np.ones_like(y))
    assert a.log_marginal_likelihood_ == pytest.approx(b.log_marginal_likelihood_, abs=1e-10)
    np.testing.assert_allclose(a.predict_latent(X)[0], b.predict_latent(X)[0], atol=1e-10)


def test_binomial_probability_of_good_follows_the_rate():
    rng = np.random.default_rng(3)
    X = rng.uniform(-2, 2, size=(80, 1))
    rate = 1 / (1 + np.exp(-3 * X[:, 0]))
    trials = np.full(80, 10)
    successes = rng.binomial(trials, rate)
    est = BinomialGPClassifier(threshold=0.8).fit(X, successes, trials)
    p_good = est.predict_proba(np.array([[-1.5], [0.0], [1.5]]))[:, 1]
    assert p_good[0] < 0.05 and p_good[2] > 0.95 and p_good[0] < p_good[1] < p_good[2]
    np.testing.assert_allclose(est.predict_rate(np.array([[0.0]])), 0.5, atol=0.15)


@pytest.mark.parametrize("bad", [np.array([11, 3]), np.array([-1, 3]), np.array([2.5, 3])])
def test_binomial_rejects_bad_counts(bad):
    with pytest.raises(LearnError, match="successes must be integers"):
        BinomialGPClassifier(optimize=False).fit(np.zeros((2, 1)) + [[0], [1]], bad, np.array([10, 10]))


def test_agrees_with_scikit_learn_at_fixed_hyperparameters():
    """scikit-learn's GPC is Laplace + logistic with zero mean: the same model."""
    X, y = _toy(n=60)
    ell, sf = np.array([0.9, 1.4, 0.7]), 1.7
    ours = GPClassifier(inference="laplace", likelihood="logit", length_scale=ell, signal_std=sf,
                        optimize=False).fit(X, y)
    theirs = GaussianProcessClassifier(kernel=ConstantKernel(sf**2) * RBF(ell), optimizer=None).fit(X, y)
    base = theirs.base_estimator_
    assert ours.log_marginal_likelihood_ == pytest.approx(base.log_marginal_likelihood_value_, abs=1e-6)
    Xs = np.random.default_rng(5).normal(size=(15, 3))
    Ks = base.kernel_(Xs, base.X_train_)
    mu_sk = Ks @ (base.y_train_ - base.pi_)
    mu, var = ours.predict_latent(Xs)
    np.testing.assert_allclose(mu, mu_sk, atol=1e-6)
    # Probabilities differ only in how each approximates the logistic-Gaussian integral.
    np.testing.assert_allclose(ours.predict_proba(Xs), theirs.predict_proba(Xs), atol=2e-3)


def test_labels_any_two_classes_and_pm1():
    X, y = _toy()
    a = GPClassifier(optimize=False).fit(X, y)
    b = GPClassifier(optimize=False).fit(X, 2 * y - 1)
    c = GPClassifier(optimize=False).fit(X, np.where(y == 1, "good", "bad"))
    np.testing.assert_allclose(a.predict_proba(X), b.predict_proba(X))
    np.testing.assert_allclose(a.predict_proba(X), c.predict_proba(X))
    assert set(c.predict(X)) <= {"good", "bad"}


def test_fit_is_deterministic_and_optimisation_improves_likelihood():
    X, y = _toy(n=50)
    a = GPClassifier(inference="laplace").fit(X, y)
    b = GPClassifier(inference="laplace").fit(X, y)
    fixed = GPClassifier(inference="laplace", optimize=False).fit(X, y)
    assert a.log_marginal_likelihood_ == b.log_marginal_likelihood_
    np.testing.assert_array_equal(a.length_scale_, b.length_scale_)
    assert a.log_marginal_likelihood_ > fixed.log_marginal_likelihood_


def test_restarts_use_random_state():
    X, y = _toy(n=30)
    a = GPClassifier(inference="laplace", n_restarts=2, random_state=1).fit(X, y)
    b = GPClassifier(inference="laplace", n_restarts=2, random_state=1).fit(X, y)
    np.testing.assert_array_equal(a.length_scale_, b.length_scale_)


@pytest.mark.parametrize("kw,match", [
    (dict(inference="vb"), "inference must be one of"),
    (dict(likelihood="cauchit"), "likelihood must be one of"),
    (dict(length_scale=[1.0, 2.0]), "one value per feature"),
    (dict(signal_std=-1.0), "signal_std must be positive"),
])
def test_bad_hyperparameters_are_named(kw, match):
    X, y = _toy()
    with pytest.raises(LearnError, match=match):
        GPClassifier(**kw).fit(X, y)


def test_rejects_more_than_two_classes():
    X, _ = _toy(n=30)
    with pytest.raises(ValueError, match="binary"):
        GPClassifier(optimize=False).fit(X, np.arange(30) % 3)


@parametrize_with_checks([GPClassifier(inference="laplace", max_iter=30), GPClassifier(inference="ep", max_iter=30)])
def test_scikit_learn_estimator_checks(estimator, check):
    check(estimator)
