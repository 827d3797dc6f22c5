"""rlstudy.exploration: softmax / epsilon-greedy behaviour, per-seed random streams."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rlstudy.exploration import (
    UniformStream,
    actions_from_uniforms,
    epsilon_schedule,
    seed_generators,
    select_actions,
    softmax_probs,
)

# -- softmax_probs -----------------------------------------------------------------------------

def test_softmax_probs_by_hand():
    q = np.array([[0.0, math.log(2.0)], [0.0, 0.0]])
    np.testing.assert_allclose(softmax_probs(q, 1.0), [[1 / 3, 2 / 3], [0.5, 0.5]], rtol=1e-12)


def test_softmax_temperature_scales_q():
    q = np.array([[0.0, 1.0, 2.0]])
    # temperature 2: exp([0, .5, 1]) / sum
    e = np.exp([0.0, 0.5, 1.0])
    np.testing.assert_allclose(softmax_probs(q, 2.0), [e / e.sum()], rtol=1e-12)
    # low temperature -> nearly greedy; high -> nearly uniform
    assert softmax_probs(q, 0.01)[0, 2] > 0.999
    np.testing.assert_allclose(softmax_probs(q, 1e6), [[1 / 3] * 3], atol=1e-5)


def test_softmax_per_seed_temperature():
    q = np.array([[0.0, 1.0], [0.0, 1.0]])
    p = softmax_probs(q, np.array([1.0, 0.5]))
    np.testing.assert_allclose(p[0], [1 / (1 + math.e), math.e / (1 + math.e)], rtol=1e-12)
    e2 = math.exp(2.0)
    np.testing.assert_allclose(p[1], [1 / (1 + e2), e2 / (1 + e2)], rtol=1e-12)


def test_softmax_is_stable_for_large_q():
    p = softmax_probs(np.array([[1000.0, 1000.0, -1000.0]]), 0.1)
    assert np.isfinite(p).all()
    np.testing.assert_allclose(p, [[0.5, 0.5, 0.0]], atol=1e-12)


# -- epsilon_schedule --------------------------------------------------------------------------

def test_epsilon_schedule_by_hand():
    np.testing.assert_allclose(epsilon_schedule(1.0, 0.1, 0.5, 6),
                               [1.0, 0.5, 0.25, 0.125, 0.1, 0.1])


def test_epsilon_schedule_first_episode_uses_epsilon_and_never_goes_below_min():
    eps = epsilon_schedule(0.3, 1.0e-4, 0.99, 2000)
    assert eps.shape == (2000,)
    assert eps[0] == 0.3
    assert eps[1] == pytest.approx(0.3 * 0.99)
    assert eps.min() == pytest.approx(1.0e-4)
    assert (np.diff(eps) <= 0).all()


def test_epsilon_schedule_decay_one_is_constant():
    np.testing.assert_array_equal(epsilon_schedule(0.2, 0.0, 1.0, 4), [0.2] * 4)


# -- actions -----------------------------------------------------------------------------------

def test_actions_from_uniforms_softmax_inverse_cdf():
    q = np.zeros((4, 4))  # uniform: cdf .25 .5 .75 1
    u = np.array([[0.0, 0.9], [0.3, 0.9], [0.6, 0.9], [0.99, 0.0]])
    np.testing.assert_array_equal(actions_from_uniforms(q, "softmax", 1.0, u), [0, 1, 2, 3])


def test_actions_from_uniforms_epsilon_greedy():
    q = np.array([[0.0, 5.0, 1.0]] * 3)
    u = np.array([[0.5, 0.0], [0.05, 0.0], [0.05, 0.99]])
    a = actions_from_uniforms(q, "epsilon_greedy", np.array([0.1, 0.1, 0.1]), u)
    np.testing.assert_array_equal(a, [1, 0, 2])  # greedy, explore -> 0, explore -> 2


def test_epsilon_zero_is_greedy_and_one_is_uniform():
    rngs = seed_generators(range(4), 0)
    q = np.tile([[0.0, 3.0, 1.0]], (4, 1))
    for _ in range(20):
        assert (select_actions(q, "epsilon_greedy", np.zeros(4), rngs) == 1).all()
    counts = np.zeros(3)
    for _ in range(600):
        counts += np.bincount(select_actions(q, "epsilon_greedy", np.ones(4), rngs), minlength=3)
    assert counts.min() > 0.25 * counts.sum()  # ~1/3 each


def test_softmax_sampling_frequencies_match_probabilities():
    q = np.array([[0.0, math.log(2.0), math.log(5.0)]])  # probs 1/8, 2/8, 5/8
    rng = seed_generators([0], 0)
    n = 8000
    counts = np.bincount([select_actions(q, "softmax", np.ones(1), rng)[0] for _ in range(n)],
                         minlength=3)
    expected = n * np.array([1, 2, 5]) / 8
    # 5 standard deviations of a binomial count
    assert (np.abs(counts - expected) < 5 * np.sqrt(expected)).all()


def test_unknown_policy_is_an_error():
    with pytest.raises(ValueError, match="policy"):
        select_actions(np.zeros((1, 2)), "greedy", np.ones(1), seed_generators([0], 0))


def test_a_seeds_actions_do_not_depend_on_the_other_seeds():
    q_all = np.random.default_rng(0).normal(size=(30, 5, 3))
    alone_rngs = seed_generators([3], 1)
    stack_rngs = seed_generators([0, 1, 2, 3, 4], 1)
    for q in q_all:
        for policy, param in (("softmax", 1.0), ("epsilon_greedy", 0.5)):
            alone = select_actions(q[3:4], policy, np.full(1, param), alone_rngs)
            stacked = select_actions(q, policy, np.full(5, param), stack_rngs)
            assert alone[0] == stacked[3]


# -- random streams ----------------------------------------------------------------------------

def test_seed_generators_are_reproducible_and_independent():
    a = [g.random(3) for g in seed_generators([0, 1], 1)]
    b = [g.random(3) for g in seed_generators([0, 1], 1)]
    c = [g.random(3) for g in seed_generators([0, 1], 2)]
    np.testing.assert_array_equal(a[0], b[0])
    assert not np.array_equal(a[0], a[1])  # seeds differ
    assert not np.array_equal(a[0], c[0])  # streams differ


@pytest.mark.parametrize("block", [3, 5, 64])
def test_uniform_stream_reads_each_seed_like_its_generator(block):
    ref = seed_generators([7, 8], 1)
    expected = [ref[0].random(40), ref[1].random(40)]
    stream = UniformStream([7, 8], 1, block=block)
    got = {0: [], 1: []}
    # uneven reads: row 1 sometimes absent, sizes vary
    for i, n in enumerate([2, 1, 3, 2, 2, 1, 3, 2, 2, 2]):
        rows = np.array([0, 1]) if i % 3 else np.array([0])
        u = stream.take(rows, n)
        assert u.shape == (rows.size, n)
        for j, r in enumerate(rows):
            got[int(r)].extend(u[j])
    for r in (0, 1):
        np.testing.assert_array_equal(got[r], expected[r][: len(got[r])])


def test_uniform_stream_rejects_more_than_a_block():
    with pytest.raises(ValueError):
        UniformStream([0], 1, block=4).take(np.array([0]), 5)
