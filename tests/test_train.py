"""rlstudy.train: the returns frame, determinism, seed independence in a stack, truncation,
and short learning smoke tests (thresholds measured with margin, see each test)."""

from __future__ import annotations

import importlib
import inspect

import numpy as np
import pandas as pd
import pytest
import torch

import rlstudy
from rlstudy.buffers import ReplayBuffer
from rlstudy.config import ConfigError, make_config
from rlstudy.metrics import returns_matrix
from rlstudy.train import resolve_device, train

train_module = importlib.import_module("rlstudy.train")  # rlstudy.train is also the function
dqn_loop = importlib.import_module("rlstudy.loops.dqn")
reinforce_loop = importlib.import_module("rlstudy.loops.reinforce")
dqn_module = importlib.import_module("rlstudy.agents.dqn")


@pytest.fixture(autouse=True)
def one_torch_thread():
    """Tiny nets on a shared 2-core machine: 2 torch threads ran DQN ~10x slower than 1."""
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


TINY_DQN = dict(algorithm="dqn", env="CartPole-v1", device="cpu", shared_hidden=16,
                value_hidden=32, advantage_hidden=32, batch_size=16, buffer_size=1000,
                learning_rate=1.0e-3, target_update_every=5, eval_episodes=0)
TINY_REINFORCE = dict(algorithm="reinforce", env="CartPole-v1", device="cpu", baseline=True,
                      learning_rate=5.0e-3, eval_episodes=0)


def cfg(base: dict, **fields):
    return make_config({**base, **fields})


def seed_rows(df: pd.DataFrame, seed: int) -> pd.DataFrame:
    return df[df["seed"] == seed].reset_index(drop=True)


# -- the returns frame -------------------------------------------------------------------------

@pytest.mark.parametrize("base", [TINY_DQN, TINY_REINFORCE], ids=["dqn", "reinforce"])
def test_returns_frame_has_one_row_per_seed_and_episode(base):
    result = train(cfg(base, episodes=3, seeds=[2, 0]))
    assert isinstance(result, rlstudy.RunResult)
    df = result.returns
    assert list(df.columns[:4]) == ["seed", "episode", "return", "length"]
    assert list(df["seed"]) == [0, 0, 0, 2, 2, 2]  # sorted by seed, then episode
    assert list(df["episode"]) == [0, 1, 2, 0, 1, 2]
    # CartPole pays 1 per step
    np.testing.assert_array_equal(df["return"].to_numpy(), df["length"].to_numpy())
    assert result.seed_steps == int(df["length"].sum())
    assert result.wall_time_s > 0 and result.device == "cpu"
    assert result.evaluation is None


@pytest.mark.parametrize("base", [TINY_DQN, TINY_REINFORCE], ids=["dqn", "reinforce"])
def test_evaluation_frame(base):
    result = train(cfg(base, episodes=2, seeds=[0, 1], eval_episodes=2))
    ev = result.evaluation
    assert list(ev.columns) == ["seed", "eval_episode", "return", "length"]
    assert len(ev) == 4 and set(ev["seed"]) == {0, 1}


# -- determinism -------------------------------------------------------------------------------

@pytest.mark.parametrize(("base", "episodes"), [(TINY_DQN, 6), (TINY_REINFORCE, 20)],
                         ids=["dqn", "reinforce"])
def test_same_config_and_seeds_give_identical_returns(base, episodes):
    c = cfg(base, episodes=episodes, seeds=[0, 1], eval_episodes=1)
    a, b = train(c), train(c)
    pd.testing.assert_frame_equal(a.returns, b.returns)
    pd.testing.assert_frame_equal(a.evaluation, b.evaluation)
    assert a.returns["return"].nunique() > 1  # not a degenerate constant curve


def test_different_seeds_give_different_returns():
    r = train(cfg(TINY_REINFORCE, episodes=10, seeds=[0, 1])).returns
    assert not np.array_equal(seed_rows(r, 0)["return"], seed_rows(r, 1)["return"])


@pytest.mark.parametrize(("base", "fields"), [
    (TINY_DQN, dict(episodes=8)),
    (TINY_DQN, dict(episodes=8, policy="epsilon_greedy", epsilon=1.0, epsilon_min=0.05,
                    epsilon_decay=0.7)),
    (TINY_DQN, dict(episodes=8, target_update="polyak")),
    (TINY_REINFORCE, dict(episodes=150, baseline=False)),
    (TINY_REINFORCE, dict(episodes=150, baseline=True)),
], ids=["dqn-softmax", "dqn-epsilon", "dqn-polyak", "reinforce", "reinforce-baseline"])
def test_seed_trained_alone_equals_seed_inside_a_stack(base, fields):
    """A seed's curve is a function of (config, seed) alone: seed 3 alone == seed 3 of [0..4],
    exactly, and so are the final networks (compared through their greedy evaluation).

    DQN seeds finish at different global steps, so the stack also shrinks mid-run."""
    alone = train(cfg(base, seeds=[3], eval_episodes=2, **fields))
    stack = train(cfg(base, seeds=[0, 1, 2, 3, 4], eval_episodes=2, **fields))
    a, s = alone.returns, seed_rows(stack.returns, 3)
    diff = np.nonzero(a["return"].to_numpy() != s["return"].to_numpy())[0]
    assert diff.size == 0, f"seed 3's returns differ from episode {diff[:1]} on"
    pd.testing.assert_frame_equal(a, s)
    pd.testing.assert_frame_equal(alone.evaluation, seed_rows(stack.evaluation, 3))


# -- termination vs truncation (bug 3) ---------------------------------------------------------

class RecordingBuffer(ReplayBuffer):
    instances: list[RecordingBuffer] = []

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.flags: list[np.ndarray] = []
        RecordingBuffer.instances.append(self)

    def add(self, obs, action, reward, next_obs, terminated):
        self.flags.append(np.array(terminated, copy=True))
        super().add(obs, action, reward, next_obs, terminated)


def test_truncated_transitions_are_stored_as_not_terminal(monkeypatch):
    """max_steps=8 cuts every CartPole episode before it can fail: the replay buffer must hold
    terminated=0 for all of them (so their TD targets bootstrap)."""
    RecordingBuffer.instances.clear()
    monkeypatch.setattr(dqn_loop, "ReplayBuffer", RecordingBuffer)
    result = train(cfg(TINY_DQN, episodes=4, seeds=[0, 1], max_steps=8))
    df = result.returns
    assert (df["length"] == 8).all() and not df["terminated"].any()
    flags = np.concatenate(RecordingBuffer.instances[0].flags)
    assert flags.size == 4 * 2 * 8 and not flags.any()


def test_terminated_transitions_are_stored_as_terminal(monkeypatch):
    RecordingBuffer.instances.clear()
    monkeypatch.setattr(dqn_loop, "ReplayBuffer", RecordingBuffer)
    result = train(cfg(TINY_DQN, episodes=3, seeds=[0]))
    df = result.returns
    assert df["terminated"].all()  # an untrained CartPole agent falls well before 500 steps
    flags = np.concatenate(RecordingBuffer.instances[0].flags)
    assert flags.sum() == 3  # exactly the last step of each episode
    ends = np.cumsum(df["length"].to_numpy()) - 1
    np.testing.assert_array_equal(np.nonzero(flags)[0], ends)


def test_time_limit_as_termination_stores_the_cut_step_as_terminal(monkeypatch):
    """The original's defect 3: with time_limit_as_termination the last step of an episode cut
    by max_steps is stored terminal (its TD target is the reward alone), while the returns
    still say the env did not terminate."""
    RecordingBuffer.instances.clear()
    monkeypatch.setattr(dqn_loop, "ReplayBuffer", RecordingBuffer)
    result = train(cfg(TINY_DQN, episodes=3, seeds=[0, 1], max_steps=8,
                       time_limit_as_termination=True))
    df = result.returns
    assert (df["length"] == 8).all() and not df["terminated"].any()
    flags = np.stack(RecordingBuffer.instances[0].flags)  # [steps, seeds]
    assert flags.shape == (3 * 8, 2)
    np.testing.assert_array_equal(flags[:, 0], np.tile(np.arange(8) == 7, 3))
    np.testing.assert_array_equal(flags[:, 1], flags[:, 0])


@pytest.mark.parametrize("as_termination", [True, False])
def test_the_dqn_target_at_the_time_limit_step(monkeypatch, as_termination):
    """Defect 3 where it acts, in the TD target the agent trains on: at the step where
    max_steps cuts an episode it is the reward alone with time_limit_as_termination, and
    reward + gamma * max_a Q_target(s', a) without it; every other step bootstraps either way.
    The cut steps are found by their replay slot (slot t holds step t), not by the stored flag."""
    slots, seen = [], []

    class SlotRecordingBuffer(ReplayBuffer):
        def indices_from_uniforms(self, u):
            idx = super().indices_from_uniforms(u)
            slots.append(idx[0].copy())  # seed 0's slots of this batch, [B]
            return idx

    real = dqn_module.td_targets

    def spy(reward, next_q, terminated, gamma):
        y = real(reward, next_q, terminated, gamma)
        seen.append((reward[0].clone(), next_q[0].amax(dim=-1), y[0].clone()))
        return y

    monkeypatch.setattr(dqn_loop, "ReplayBuffer", SlotRecordingBuffer)
    monkeypatch.setattr(dqn_module, "td_targets", spy)
    c = cfg(TINY_DQN, episodes=3, seeds=[0], max_steps=8, batch_size=4,
            time_limit_as_termination=as_termination)
    df = train(c).returns
    assert (df["length"] == 8).all() and not df["terminated"].any()  # every episode is cut
    assert len(slots) == len(seen) > 0 and 3 * 8 < c.buffer_size  # the ring never wraps
    cut = np.concatenate(slots) % 8 == 7  # [updates * B]: the last step of an episode
    reward, best, y = (torch.cat(parts) for parts in zip(*seen))
    assert cut.any() and (~cut).any() and (best[cut].abs() > 1e-3).all()  # the cases differ
    bootstrap = reward + c.gamma * best
    torch.testing.assert_close(y[cut], reward[cut] if as_termination else bootstrap[cut])
    torch.testing.assert_close(y[~cut], bootstrap[~cut])


def test_time_limit_as_termination_stops_the_critics_bootstrap(monkeypatch):
    """REINFORCE: the episode buffer marks a cut episode terminated only under defect 3."""
    seen = []
    real = reinforce_loop.ReinforceAgent.update

    def spy(self, buf):
        seen.append(buf.terminated.copy())
        return real(self, buf)

    monkeypatch.setattr(reinforce_loop.ReinforceAgent, "update", spy)
    for flag in (False, True):
        df = train(cfg(TINY_REINFORCE, episodes=2, seeds=[0], max_steps=6,
                       time_limit_as_termination=flag)).returns
        assert (df["length"] == 6).all() and not df["terminated"].any()
    assert [bool(t[0]) for t in seen] == [False, False, True, True]


@pytest.mark.parametrize("threads", [1, 2, None])
def test_threads_do_not_change_returns_and_are_restored(threads):
    before = torch.get_num_threads()
    a = train(cfg(TINY_DQN, episodes=3, seeds=[0]), threads=threads).returns
    assert torch.get_num_threads() == before
    b = train(cfg(TINY_DQN, episodes=3, seeds=[0])).returns
    pd.testing.assert_frame_equal(a, b)


def test_training_runs_on_one_torch_thread_by_default(monkeypatch):
    """``threads`` defaults to 1 (more threads than free cores made runs 20-25x slower): a
    caller on 2 threads trains on 1 (seen from inside every DQN gradient step) and is back on 2
    afterwards. This file's autouse fixture sets 1 thread, so the test sets 2 itself."""
    assert inspect.signature(train).parameters["threads"].default == 1
    seen: list[int] = []
    real = dqn_loop.DQNAgent.update

    def spy(self, *args, **kwargs):
        seen.append(torch.get_num_threads())
        return real(self, *args, **kwargs)

    monkeypatch.setattr(dqn_loop.DQNAgent, "update", spy)
    torch.set_num_threads(2)
    assert torch.get_num_threads() == 2
    train(cfg(TINY_DQN, episodes=2, seeds=[0], batch_size=4))
    assert seen and set(seen) == {1}
    assert torch.get_num_threads() == 2


def test_reinforce_truncated_episodes_are_not_terminated():
    df = train(cfg(TINY_REINFORCE, episodes=3, seeds=[0], max_steps=6)).returns
    assert (df["length"] == 6).all() and not df["terminated"].any()


# -- progress and device -----------------------------------------------------------------------

def test_progress_counts_episodes_with_the_seeds_in_its_label():
    bars = []

    class Bar:
        def __init__(self, total, desc):
            self.total, self.desc, self.n, self.closed = total, desc, 0, False
            bars.append(self)

        def update(self, n):
            self.n += n

        def close(self):
            self.closed = True

    train(cfg(TINY_REINFORCE, episodes=3, seeds=[0, 1]), progress=Bar)
    train(cfg(TINY_DQN, episodes=2, seeds=[0, 1]), progress=Bar)
    assert [(b.total, b.n, b.closed) for b in bars] == [(3, 3, True), (2, 2, True)]
    assert [b.desc for b in bars] == ["reinforce CartPole-v1, 2 seeds", "dqn CartPole-v1, 2 seeds"]


def test_resolve_device():
    assert resolve_device("cpu") == torch.device("cpu")
    assert resolve_device("auto").type == ("cuda" if torch.cuda.is_available() else "cpu")
    if not torch.cuda.is_available():
        with pytest.raises(ConfigError, match="field 'device': 'cuda' .* no GPU; use device: auto"):
            resolve_device("cuda")


# -- learning smoke tests ----------------------------------------------------------------------

def test_reinforce_with_baseline_learns_cartpole():
    """Measured over seeds 0-11 (150 episodes, lr 5e-3): first-30 means 18-27, last-30 means
    23-184; every pair of seeds improved its mean by >= 66. Threshold: +25 and x1.5."""
    result = train(cfg(TINY_REINFORCE, episodes=150, seeds=[0, 1]))
    _, m = returns_matrix(result.returns)
    first, last = m[:, :30].mean(), m[:, -30:].mean()
    assert last > first + 25.0 and last > 1.5 * first, (first, last)


def test_dqn_learns_cartpole_within_a_short_budget():
    """Measured over seeds 0-7 (30 episodes capped at 100 steps, lr 3e-3): first-10 means
    16-31 (random play), last-10 means 80-100. Threshold: each seed >= 50 and >= 2x its start."""
    c = cfg(TINY_DQN, episodes=30, max_steps=100, seeds=[0, 1], learning_rate=3.0e-3,
            shared_hidden=32, value_hidden=64, advantage_hidden=64, batch_size=32,
            target_update_every=20, buffer_size=50000)
    _, m = returns_matrix(train(c).returns)
    first, last = m[:, :10].mean(axis=1), m[:, -10:].mean(axis=1)
    assert (last >= 50.0).all() and (last >= 2.0 * first).all(), (first, last)


def test_reinforce_records_the_entropy_beside_the_return():
    """A tiny run's returns carry entropy: finite, within [0, log 2] on CartPole; DQN's not."""
    df = train(cfg(TINY_REINFORCE, episodes=3, seeds=[0, 1])).returns
    assert list(df.columns) == ["seed", "episode", "return", "length", "terminated", "entropy"]
    assert df["entropy"].between(0.0, np.log(2) + 1e-6).all()
    assert "entropy" not in train(cfg(TINY_DQN, episodes=1, seeds=[0])).returns.columns


def test_a_uniform_policy_acts_at_random_and_seeds_stay_apart():
    base = dict(algorithm="uniform", env="Acrobot-v1", eval_episodes=0, max_steps=50)
    both = train(cfg(base, episodes=2, seeds=[0, 1])).returns
    alone = train(cfg(base, episodes=2, seeds=[1])).returns
    pd.testing.assert_frame_equal(seed_rows(both, 1), seed_rows(alone, 1))
    assert (both["length"] == 50).all() and (both["return"] == -50.0).all()
