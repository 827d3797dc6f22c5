"""rlstudy.buffers: replay ring buffers, episode buffers, discounted returns."""

from __future__ import annotations

import numpy as np
import pytest

from rlstudy.buffers import EpisodeBuffer, ReplayBuffer, discounted_returns
from rlstudy.exploration import seed_generators


def fill(buf: ReplayBuffer, n: int) -> None:
    """Transition i of seed k has obs = [10k + i, 0], action i, reward i, next_obs obs + 1."""
    for i in range(n):
        obs = np.array([[10.0 * k + i, 0.0] for k in range(buf.obs.shape[0])], np.float32)
        s = buf.obs.shape[0]
        buf.add(obs, np.full(s, i), np.full(s, float(i)), obs + 1.0, np.full(s, float(i % 2)))


# -- ReplayBuffer ------------------------------------------------------------------------------

def test_replay_buffer_shapes_and_dtypes():
    buf = ReplayBuffer(2, 5, 3)
    assert buf.obs.shape == (2, 5, 3) and buf.obs.dtype == np.float32
    assert buf.action.shape == (2, 5) and buf.action.dtype == np.int64
    assert buf.reward.dtype == np.float32 and buf.terminated.dtype == np.float32
    assert len(buf) == 0


def test_replay_buffer_fills_then_wraps_around():
    buf = ReplayBuffer(2, 3, 2)
    fill(buf, 2)
    assert (len(buf), buf.pos) == (2, 2)
    fill_more = ReplayBuffer(2, 3, 2)
    fill(fill_more, 5)  # slots: 0 <- 3, 1 <- 4, 2 <- 2
    assert (len(fill_more), fill_more.pos) == (3, 2)
    np.testing.assert_array_equal(fill_more.action[0], [3, 4, 2])
    np.testing.assert_array_equal(fill_more.obs[1, :, 0], [13.0, 14.0, 12.0])
    np.testing.assert_array_equal(fill_more.next_obs[1, :, 0], [14.0, 15.0, 13.0])
    np.testing.assert_array_equal(fill_more.terminated[0], [1.0, 0.0, 0.0])


def test_sampling_only_touches_filled_slots():
    buf = ReplayBuffer(3, 100, 2)
    fill(buf, 4)
    idx = buf.sample_indices(seed_generators([0, 1, 2], 2), 500)
    assert idx.shape == (3, 500)
    assert idx.min() == 0 and idx.max() == 3  # all four filled slots, nothing beyond
    u = np.array([[0.0, 0.2499, 0.25, 0.999999]] * 3)
    np.testing.assert_array_equal(buf.indices_from_uniforms(u), [[0, 0, 1, 3]] * 3)
    big = buf.indices_from_uniforms(np.random.default_rng(0).random((3, 1000)))
    assert big.min() == 0 and big.max() == 3


def test_sample_returns_matching_transitions_per_seed():
    buf = ReplayBuffer(2, 8, 2)
    fill(buf, 6)
    obs, action, reward, next_obs, term = buf.sample(seed_generators([0, 1], 2), 16)
    assert obs.shape == (2, 16, 2) and action.shape == (2, 16)
    for k in range(2):
        np.testing.assert_array_equal(obs[k, :, 0], 10.0 * k + action[k])  # same transition
        np.testing.assert_array_equal(reward[k], action[k].astype(np.float32))
        np.testing.assert_array_equal(next_obs[k], obs[k] + 1.0)
        np.testing.assert_array_equal(term[k], (action[k] % 2).astype(np.float32))


def test_gather_takes_each_seeds_own_slots():
    buf = ReplayBuffer(2, 4, 2)
    fill(buf, 4)
    obs, action, *_ = buf.gather(np.array([[0, 3], [2, 2]]))
    np.testing.assert_array_equal(action, [[0, 3], [2, 2]])
    np.testing.assert_array_equal(obs[:, :, 0], [[0.0, 3.0], [12.0, 12.0]])


def test_replay_select_keeps_seeds_in_order():
    buf = ReplayBuffer(3, 4, 2)
    fill(buf, 2)
    buf.select(np.array([2, 0]))
    assert buf.obs.shape[0] == 2
    np.testing.assert_array_equal(buf.obs[:, 1, 0], [21.0, 1.0])
    fill(buf, 1)  # still writable after select
    assert len(buf) == 3


# -- EpisodeBuffer -----------------------------------------------------------------------------

def test_episode_buffer_records_and_masks():
    buf = EpisodeBuffer(2, 4, 1)
    buf.start(0, np.array([0.0]))
    buf.start(1, np.array([10.0]))
    for t in range(3):
        buf.add(0, t, 1.0, np.array([t + 1.0]), terminated=t == 2)
    buf.add(1, 1, 2.0, np.array([11.0]), terminated=False)
    np.testing.assert_array_equal(buf.length, [3, 1])
    np.testing.assert_array_equal(buf.terminated, [True, False])
    np.testing.assert_array_equal(buf.obs[0, :, 0], [0.0, 1.0, 2.0, 3.0, 0.0])
    np.testing.assert_array_equal(buf.mask(), [[1, 1, 1, 0], [1, 0, 0, 0]])
    # start() clears the previous episode
    buf.start(0, np.array([5.0]))
    assert buf.length[0] == 0 and not buf.terminated[0]
    assert buf.reward[0].sum() == 0 and buf.obs[0, 1:].sum() == 0


# -- discounted_returns ------------------------------------------------------------------------

def test_discounted_returns_three_steps_by_hand():
    # rewards 1, 2, 3, gamma 0.5: G2 = 3, G1 = 2 + 1.5 = 3.5, G0 = 1 + 1.75 = 2.75
    g = discounted_returns(np.array([[1.0, 2.0, 3.0]], np.float32), np.array([3]), 0.5)
    np.testing.assert_allclose(g, [[2.75, 3.5, 3.0]])


def test_discounted_returns_ignore_padding_after_each_episode():
    reward = np.array([[1.0, 2.0, 3.0, 9.0], [1.0, 1.0, 7.0, 7.0]], np.float32)
    g = discounted_returns(reward, np.array([3, 2]), 0.5)
    np.testing.assert_allclose(g, [[2.75, 3.5, 3.0, 0.0], [1.5, 1.0, 0.0, 0.0]])


@pytest.mark.parametrize("gamma", [1.0, 0.99])
def test_discounted_returns_match_a_direct_sum(gamma):
    rng = np.random.default_rng(0)
    reward = rng.normal(size=(2, 7)).astype(np.float32)
    length = np.array([7, 5])
    g = discounted_returns(reward, length, gamma)
    for k in range(2):
        for t in range(length[k]):
            direct = sum(gamma ** (j - t) * reward[k, j] for j in range(t, length[k]))
            assert g[k, t] == pytest.approx(direct, rel=1e-5)
