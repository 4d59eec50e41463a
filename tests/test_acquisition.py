"""Adaptive sampling's choice (surrogates.acquisition): the criteria, the spread of a batch.

A stand-in model with closed-form answers makes the expected picks known:
its members disagree in proportion to a known input, and its crack growth
crosses its natural wear at a known value of another.
"""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings, strategies as st
from scipy.stats import norm

import surrogates
from surrogates.acquisition import DECISION_DOUBT, decision_doubt, select_scenarios

ROOT = Path(__file__).resolve().parents[1]
PAIR = ("crack_growth_mm_per_MGT", "natural_wear_mm_per_MGT")


class StandinModel:
    """Answers of closed form: spread ``0.1 + x``, crack growth ``y`` against wear 0.5.

    Inputs ``x`` and ``y`` in [0, 1]; encoded as themselves over the scale
    of a uniform coordinate, as a fitted model standardises them.
    """

    target_names_ = list(PAIR)
    numeric_inputs_ = ["x", "y"]
    crack_std = 0.05

    def predict_fitted_scale(self, X):
        Z = X[["x", "y"]].to_numpy() / 12 ** -0.5
        spread = np.column_stack([0.1 + X["x"].to_numpy()] * 2)
        return Z, np.zeros_like(spread), spread

    def predict_frame(self, X):
        n = len(X)
        return pd.DataFrame({PAIR[0]: X["y"].to_numpy(),
                             f"{PAIR[0]}_std": np.full(n, self.crack_std),
                             PAIR[1]: np.full(n, 0.5), f"{PAIR[1]}_std": np.zeros(n)})


def grid(k=21):
    x, y = np.meshgrid(np.linspace(0, 1, k), np.linspace(0, 1, k))
    return pd.DataFrame({"x": x.ravel(), "y": y.ravel()})


def test_decision_doubt_is_the_normal_probability_of_the_wrong_sign_and_its_expected_error():
    # U = |a - b| / sqrt(sa^2 + sb^2): 0 -> 1/2, 1 -> Phi(-1), 3 -> Phi(-3) (Echard et al. 2011);
    # the expected error E[max(0, -D)] of D ~ N(|d|, s): s phi(U) - |d| Phi(-U) (Jones et al.
    # 1998, eq. 15), s / sqrt(2 pi) on the boundary
    a = np.array([1.0, 1.5, 2.5, 0.0])
    answers = {"a": a, "a_std": np.full(4, 0.3), "b": np.ones(4), "b_std": np.full(4, 0.4)}
    probability, error = decision_doubt(answers, [("a", "b")])
    u = np.array([0.0, 1.0, 3.0])
    assert probability[:3] == pytest.approx(norm.cdf(-u), rel=1e-12)
    assert error[:3] == pytest.approx(0.5 * norm.pdf(u) - 0.5 * u * norm.cdf(-u), rel=1e-12)
    # by quadrature of the same normal
    d = np.linspace(-8, 8, 200001) * 0.5 + 0.5
    weight = norm.pdf(d, 0.5, 0.5) * (d[1] - d[0])
    assert error[1] == pytest.approx(np.sum(np.clip(-d, 0, None) * weight), rel=1e-6)
    # negative answers are read as 0, as the planner reads them: -1 against 1 is |U| = 2
    answers["a"] = np.array([1.0, 1.5, 2.5, -1.0])
    assert decision_doubt(answers, [("a", "b")])[0][3] == pytest.approx(norm.cdf(-2.0))


def test_decision_doubt_of_a_sure_answer_is_zero_and_pairs_take_the_larger():
    answers = {"a": np.array([1.0, 2.0]), "a_std": np.zeros(2), "b": np.array([1.0, 1.0]),
               "b_std": np.zeros(2), "c": np.array([0.0, 1.0]), "c_std": np.array([1.0, 1.0])}
    probability, error = decision_doubt(answers, [("a", "b")])
    assert probability.tolist() == [0.5, 0.0] and error.tolist() == [0.0, 0.0]
    probability, error = decision_doubt(answers, [("a", "b"), ("c", "b")])
    assert probability == pytest.approx([0.5, 0.5])
    assert error == pytest.approx([norm.pdf(1.0) - norm.cdf(-1.0), norm.pdf(0.0)])


def test_a_likely_error_between_tiny_rates_ranks_below_a_less_likely_one_between_large():
    # both coin tosses would rank alike by probability; the expected error tells them apart
    answers = {"a": np.array([1e-5, 0.10]), "a_std": np.array([1e-5, 0.05]),
               "b": np.array([1e-5, 0.15]), "b_std": np.array([1e-5, 0.05])}
    probability, error = decision_doubt(answers, [("a", "b")])
    assert probability[0] > probability[1] > DECISION_DOUBT
    assert error[1] > 100 * error[0]


def test_disagreement_alone_takes_the_largest_spread_first_and_spreads_the_batch():
    selection = select_scenarios(StandinModel(), grid(), 6, decisions=(), decision_share=0.5)
    chosen = grid().iloc[selection.index]
    assert list(selection.criterion) == ["disagreement"] * 6
    assert chosen["x"].iloc[0] == 1.0            # the largest spread
    assert selection.score[0] == pytest.approx(1.1)
    # the penalisation keeps the picks apart (its length: 6 points in 2 dimensions, 0.41
    # of the range) while the largest spread still draws them: both corners of its edge
    # first, and half the batch on that edge
    points = chosen[["x", "y"]].to_numpy()
    distances = np.hypot(*(points[:, None, :] - points[None, :, :]).transpose(2, 0, 1))
    assert distances[np.triu_indices(6, 1)].min() >= 0.5
    assert chosen["y"].iloc[:2].tolist() == [0.0, 1.0]
    assert (chosen["x"] == 1.0).sum() == 3 and selection.score.mean() > 0.6


def test_decision_picks_lie_at_the_boundary():
    selection = select_scenarios(StandinModel(), grid(), 8, decisions=[PAIR],
                                 decision_share=0.5)
    chosen = grid().iloc[selection.index]
    by_decision = chosen[selection.criterion == "decision"]
    assert len(by_decision) == 4
    # crack growth y against wear 0.5 with std 0.05: the boundary is y = 0.5
    assert (np.abs(by_decision["y"] - 0.5) <= 0.1).all()
    assert by_decision["x"].nunique() == 4            # spread along the boundary
    assert selection.summary()["decision"]["n"] == 4
    assert selection.summary()["disagreement"]["n"] == 4


def test_fewer_candidates_in_doubt_leave_the_rest_to_disagreement():
    model = StandinModel()
    model.crack_std = 0.01            # in doubt only at y = 0.5 (|U| = 0 there, 5 at 0.45)
    frame = grid()
    in_doubt = int(np.count_nonzero(decision_doubt(model.predict_frame(frame), [PAIR])[0]
                                    > DECISION_DOUBT))
    assert in_doubt == 21
    selection = select_scenarios(model, frame, 30, decisions=[PAIR], decision_share=1.0)
    assert np.count_nonzero(selection.criterion == "decision") == 21
    assert np.count_nonzero(selection.criterion == "disagreement") == 9


@settings(max_examples=25, deadline=None)
@given(n=st.integers(1, 60), share=st.floats(0.0, 1.0))
def test_every_batch_is_n_distinct_candidates_and_repeatable(n, share):
    frame = grid(9)
    first = select_scenarios(StandinModel(), frame, n, decisions=[PAIR], decision_share=share)
    again = select_scenarios(StandinModel(), frame, n, decisions=[PAIR], decision_share=share)
    assert len(first.index) == n == len(set(first.index.tolist()))
    assert np.array_equal(first.index, again.index)


def test_bad_requests_get_one_line_errors():
    with pytest.raises(ValueError, match=r"n must be an integer in \[1, 441\]"):
        select_scenarios(StandinModel(), grid(), 0)
    with pytest.raises(ValueError, match=r"n must be an integer in \[1, 441\]"):
        select_scenarios(StandinModel(), grid(), 442)
    with pytest.raises(ValueError, match=r"decision_share must be in \[0, 1\]"):
        select_scenarios(StandinModel(), grid(), 3, decision_share=1.5)
    with pytest.raises(ValueError, match="decision target.*tgamma_N not predicted"):
        select_scenarios(StandinModel(), grid(), 3, decisions=[("tgamma_N", PAIR[1])])


def test_the_shipped_model_chooses_inside_the_space_and_near_its_decisions():
    from highfi.doe import load_space
    from highfi.doe.sampling import sample_with_report

    from planner.decisions import decision_pairs

    model = surrogates.load(ROOT / "planner/data/default_model", estimator=False)
    space = load_space(ROOT / "datasets/default_space.toml")
    pool, _ = sample_with_report(space, 2000, 5, optimize=False)
    pairs = decision_pairs(model.target_names_)
    assert pairs == [PAIR, tuple(f"low_{name}" for name in PAIR)]
    selection = select_scenarios(model, pool, 40, decisions=pairs)
    doubt, _ = decision_doubt(model.predict_frame(pool), pairs)
    by_decision = selection.index[selection.criterion == "decision"]
    assert len(by_decision) == 20 and (doubt[by_decision] > DECISION_DOUBT).all()
    # the disagreement picks are where the ensemble's members spread most (spread out, so
    # not all of them among the very largest; the decision picks, made first, penalise
    # their neighbours, which may hold the pool's largest spreads)
    _, _, spread = model.predict_fitted_scale(pool)
    pool_spread = spread.mean(axis=1)
    picked = pool_spread[selection.index[selection.criterion == "disagreement"]]
    assert picked.max() >= np.quantile(pool_spread, 0.98)
    assert np.median(picked) > np.quantile(pool_spread, 0.75)
