"""The search methods on scores whose optimum is known: analytic ones and a fitted GP."""

import numpy as np
import pytest

from grasplab.errors import SearchError
from grasplab.hands import Grasp
from grasplab.learn.model_io import FittedModel
from grasplab.learn.pipeline import PipelineSpec, make_pipeline
from grasplab.search import (
    CMAES,
    METHODS,
    Evaluation,
    Objective,
    Perturbation,
    SearchSettings,
    improve_grasp,
    model_evaluation,
)

SEED = Grasp("s", "box", [0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], spread=0.5)
OPT = np.array([0.02, -0.015, 0.01])
SPREAD_OPT = 0.8


class Analytic:
    """P(good) = exp(-|p - OPT|^2 / (2 s^2) - (spread - SPREAD_OPT)^2 / (2 * 0.2^2)); grasps with
    x > ``wall`` are invalid (an infeasible region). Records every grasp it was asked about."""

    def __init__(self, s=0.015, wall=np.inf):
        self.s, self.wall, self.seen, self.calls = s, wall, [], 0

    def __call__(self, grasps):
        self.calls += 1
        self.seen += list(grasps)
        P = np.array([g.position for g in grasps])
        sp = np.array([g.spread for g in grasps])
        logp = -((P - OPT) ** 2).sum(1) / (2 * self.s**2) - (sp - SPREAD_OPT) ** 2 / (2 * 0.2**2)
        valid = P[:, 0] <= self.wall
        prob = np.where(valid, np.exp(logp), np.nan)
        return Evaluation(prob=prob, mean=np.where(valid, logp, np.nan), var=np.where(valid, 0.1, np.nan),
                          valid=valid, reason=tuple("" if v else "infeasible: wall" for v in valid))


@pytest.mark.parametrize("method", METHODS)
def test_reaches_a_known_optimum(method):
    ev = Analytic()
    res = improve_grasp(SEED, ev, method, settings=SearchSettings(target=0.95, budget=3000, patience=800), rng=1)
    assert res.stop_reason == "target", (method, res.score, res.evaluations)
    assert res.score >= 0.95 and res.improved
    assert np.linalg.norm(res.best.position - OPT) < 0.006
    assert res.seed_score < 0.1
    # the path's best score never falls, and it ends at the result
    scores = [s.score for s in res.path]
    assert all(b >= a for a, b in zip(scores, scores[1:]))
    assert res.path[-1].best == res.best and res.path[-1].evaluations == res.evaluations


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("budget", [1, 7, 57, 200])
def test_budget_is_never_exceeded(method, budget):
    ev = Analytic(s=0.002)  # far optimum: the target is not reached
    res = improve_grasp(SEED, ev, method, settings=SearchSettings(target=0.999, budget=budget, patience=1000), rng=0)
    assert res.evaluations == len(ev.seen) == budget
    assert res.stop_reason == "budget"
    assert ev.calls == len(res.path)  # one evaluator call per round


@pytest.mark.parametrize("method", METHODS)
def test_infeasible_candidates_are_never_returned(method):
    ev = Analytic(wall=0.008)  # the optimum (x = 0.02) lies in the infeasible region
    res = improve_grasp(SEED, ev, method, settings=SearchSettings(target=0.99, budget=600, patience=1000), rng=2)
    bad = {g.id for g in ev.seen if g.position[0] > 0.008}
    assert bad, "the search never tried the infeasible region, so this test shows nothing"
    assert res.n_invalid == len(bad)
    for step in res.path:
        assert step.best is not None and step.best.id not in bad and step.best.position[0] <= 0.008
    assert res.best.position[0] <= 0.008 and res.score > res.seed_score


def test_an_infeasible_seed_is_not_returned():
    ev = Analytic(wall=-0.001)  # the seed (x = 0) is infeasible, x <= -1 mm is not
    res = improve_grasp(SEED, ev, "alg1", settings=SearchSettings(budget=200), rng=0)
    assert not res.seed_valid and np.isnan(res.seed_score)
    assert res.best is not None and res.best.position[0] <= -0.001 and res.improved
    nothing = improve_grasp(SEED, Analytic(wall=-1.0), "cem", settings=SearchSettings(budget=50, patience=40), rng=0)
    assert nothing.best is None and not nothing.improved and np.isnan(nothing.score)


@pytest.mark.parametrize("method", METHODS)
def test_same_seed_same_path_other_seed_other_path(method):
    s = SearchSettings(target=0.99, budget=300, patience=1000)
    a = improve_grasp(SEED, Analytic(), method, settings=s, rng=5)
    b = improve_grasp(SEED, Analytic(), method, settings=s, rng=np.random.default_rng(5))
    c = improve_grasp(SEED, Analytic(), method, settings=s, rng=6)
    assert [st.best for st in a.path] == [st.best for st in b.path]
    assert [st.score for st in a.path] == [st.score for st in b.path]
    assert [st.best for st in a.path] != [st.best for st in c.path]


def test_algorithm1_rounds_are_20_then_80():
    res = improve_grasp(SEED, Analytic(s=0.002), "alg1", settings=SearchSettings(target=0.999, budget=400,
                                                                                patience=1000), rng=0)
    assert [s.n_candidates for s in res.path[:4]] == [1, 20, 80, 80]


def test_target_reached_by_the_seed_stops_at_once():
    seed = Grasp("at", "box", OPT, [1, 0, 0, 0], spread=SPREAD_OPT)
    res = improve_grasp(seed, Analytic(), "cmaes", settings=SearchSettings(target=0.9), rng=0)
    assert res.stop_reason == "target" and res.evaluations == 1 and res.best == seed and not res.improved


def test_no_improvement_stops_after_patience_evaluations():
    flat = lambda gs: Evaluation(prob=np.full(len(gs), 0.3), mean=np.zeros(len(gs)), var=np.ones(len(gs)),  # noqa: E731
                                 valid=np.ones(len(gs), bool))
    res = improve_grasp(SEED, flat, "cem", settings=SearchSettings(budget=10_000, patience=80), rng=0)
    assert res.stop_reason == "no improvement" and res.rounds == 4 and res.best == SEED  # 4 rounds of 20
    res = improve_grasp(SEED, flat, "alg1", settings=SearchSettings(budget=10_000, patience=80), rng=0)
    assert res.stop_reason == "no improvement" and res.rounds == 2  # 20 + 80 candidates


def test_lower_confidence_bound_stays_where_the_model_is_sure():
    """Latent mean rises with x up to 50 mm, but the model knows little beyond x = 10 mm
    (latent variance 4 there, 0.01 inside): P(good) is highest far out (0.90 against 0.73), the
    LCB with k = 3 is highest at the edge of what is known (0.7 against -1)."""
    def ev(gs):
        x = np.array([g.position[0] for g in gs])
        mean = 100 * np.minimum(x, 0.05)
        var = np.where(x > 0.01, 4.0, 0.01)
        return Evaluation(prob=1 / (1 + np.exp(-mean / np.sqrt(1 + var))), mean=mean, var=var,
                          valid=np.ones(len(gs), bool))

    kw = dict(budget=800, patience=1000, target=1.0)
    mean = improve_grasp(SEED, ev, "cmaes", settings=SearchSettings(**kw), rng=0)
    lcb = improve_grasp(SEED, ev, "cmaes", settings=SearchSettings(objective=Objective("lcb", 3.0), **kw), rng=0)
    assert mean.best.position[0] > 0.03
    assert 0.008 < lcb.best.position[0] <= 0.01
    assert lcb.objective == pytest.approx(100 * lcb.best.position[0] - 3 * 0.1)
    assert lcb.std == pytest.approx(0.1) and mean.std == pytest.approx(2.0)


def test_fitted_gp_whose_good_region_is_known():
    """A real GP pipeline fitted on grasp positions: good iff (x, y) lies within 25 mm of
    (30, -20) mm (the seed at the origin lies 36 mm away). Every method must walk from the seed at the origin into that region."""
    rng = np.random.default_rng(0)
    X = rng.uniform(-0.06, 0.06, size=(300, 2))
    y = (np.linalg.norm(X - [0.03, -0.02], axis=1) < 0.025).astype(int)
    pipe = make_pipeline(PipelineSpec(select="all")).fit(X, y)
    model = FittedModel(pipe, ("x", "y"), 0.5, 0.05, 0.8)

    def evaluate(grasps):
        return model_evaluation(model, np.array([g.position[:2] for g in grasps]))

    for method in METHODS:
        res = improve_grasp(SEED, evaluate, method, settings=SearchSettings(target=0.8, budget=1500, patience=600),
                            perturbation=Perturbation(sigma_position=0.005), rng=3)
        assert res.seed_score < 0.2
        assert res.stop_reason == "target" and res.score >= 0.8, (method, res.score)
        assert np.linalg.norm(res.best.position[:2] - [0.03, -0.02]) < 0.025, method
        assert res.path[-1].embedding.shape == (2,)  # principal components of (x, y)


def test_bad_input_raises_search_errors():
    with pytest.raises(SearchError, match="valid: alg1, cmaes, cem"):
        improve_grasp(SEED, Analytic(), "pso")
    with pytest.raises(SearchError, match="budget"):
        SearchSettings(budget=0)
    with pytest.raises(SearchError, match="target"):
        SearchSettings(target=1.5)
    with pytest.raises(SearchError, match="objective"):
        Objective("ucb")
    with pytest.raises(SearchError, match="sigma_position"):
        Perturbation(sigma_position=-1.0)
    with pytest.raises(SearchError, match="returned 1 scores for 20"):
        improve_grasp(SEED, lambda gs: Analytic()(gs[:1]), "alg1", settings=SearchSettings(budget=50))
    with pytest.raises(SearchError, match="must return an Evaluation"):
        improve_grasp(SEED, lambda gs: [0.5] * len(gs), "alg1")
    with pytest.raises(SearchError, match="prob must lie"):
        Evaluation(prob=[1.5], mean=[0.0], var=[1.0], valid=[True])


@pytest.mark.slow
def test_cmaes_quality_is_pinned():
    """What CMA-ES reaches within a budget, averaged over seeds: bounds that the tutorial's
    algorithm met before it came from the ``cmaes`` package and meets since (the path itself is
    free to change)."""
    # a smooth 7-d objective through the bare ask/tell interface: 30 generations of 20
    target = np.linspace(-2.0, 2.0, 7)
    bests = []
    for seed in range(5):
        strategy, rng, best = CMAES(7), np.random.default_rng(seed), -np.inf
        for _ in range(30):
            z = strategy.ask(rng)
            values = -((z - target) ** 2).sum(axis=1)
            strategy.tell(z, values)
            best = max(best, float(values.max()))
        bests.append(best)
    assert min(bests) > -0.03, bests  # from |target| = 3.7 offset units away; 1e-2 order reached
    # the fake evaluator: a narrow optimum 27 mm from the seed (s = 4 mm), 400 evaluations
    scores = [improve_grasp(SEED, Analytic(s=0.004), "cmaes",
                            settings=SearchSettings(target=0.999, budget=400, patience=1000), rng=r).score
              for r in range(10)]
    assert np.mean(scores) >= 0.9 and min(scores) >= 0.7, scores
    # the wide optimum: the 0.95 target within 350 evaluations, 260 on average
    spent = [improve_grasp(SEED, Analytic(), "cmaes", settings=SearchSettings(target=0.95, budget=3000, patience=800),
                           rng=r) for r in range(10)]
    assert all(res.stop_reason == "target" for res in spent)
    assert max(res.evaluations for res in spent) <= 350 and np.mean([res.evaluations for res in spent]) <= 260
    # an optimum behind a wall of infeasible grasps: the best feasible score near the wall
    walled = [improve_grasp(SEED, Analytic(wall=0.008), "cmaes",
                            settings=SearchSettings(target=0.99, budget=600, patience=1000), rng=r).score
              for r in range(5)]
    assert min(walled) >= 0.7, walled
