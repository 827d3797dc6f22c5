"""rlstudy.agents.dqn: TD targets (bug 3), target-network sync (bug 2), the stacked agent."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from rlstudy.agents.dqn import DQNAgent, td_targets
from rlstudy.config import make_config
from rlstudy.nets import DuelingQNetwork
from rlstudy.stacked import build_seeded

CPU = torch.device("cpu")
OBS_DIM, N_ACTIONS, B = 4, 2, 8


def agent(seeds=(0, 1), **fields) -> DQNAgent:
    raw = dict(algorithm="dqn", env="CartPole-v1", seeds=list(seeds), device="cpu",
               shared_hidden=8, value_hidden=12, advantage_hidden=10, batch_size=B,
               learning_rate=1.0e-2)
    raw.update(fields)
    return DQNAgent(make_config(raw), OBS_DIM, N_ACTIONS, CPU)


def fixed_batch(n_seeds: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    return (rng.normal(size=(n_seeds, B, OBS_DIM)).astype(np.float32),
            rng.integers(0, N_ACTIONS, size=(n_seeds, B)).astype(np.int64),
            rng.normal(size=(n_seeds, B)).astype(np.float32),
            rng.normal(size=(n_seeds, B, OBS_DIM)).astype(np.float32),
            (rng.random((n_seeds, B)) < 0.2).astype(np.float32))


def same(a, b) -> bool:
    return all(torch.equal(a.params[n], b.params[n]) for n in a.names)


# -- td_targets --------------------------------------------------------------------------------

def test_td_targets_by_hand():
    reward = torch.tensor([[1.0, 1.0, 0.0]])
    next_q = torch.tensor([[[1.0, 3.0], [1.0, 3.0], [-2.0, -1.0]]])
    terminated = torch.tensor([[0.0, 1.0, 0.0]])
    y = td_targets(reward, next_q, terminated, 0.9)
    torch.testing.assert_close(y, torch.tensor([[1.0 + 0.9 * 3.0, 1.0, -0.9]]))


def test_td_targets_bootstrap_on_truncation_not_on_termination():
    """A truncated step is stored with terminated = 0, so its target bootstraps."""
    reward = torch.ones(1, 2)
    next_q = torch.full((1, 2, N_ACTIONS), 10.0)
    truncated_not_terminated = torch.tensor([[0.0, 1.0]])
    y = td_targets(reward, next_q, truncated_not_terminated, 0.5)
    assert y[0, 0] == pytest.approx(6.0)  # 1 + 0.5 * 10: bootstraps
    assert y[0, 1] == pytest.approx(1.0)  # terminal: reward only


# -- the agent ---------------------------------------------------------------------------------

def test_agent_seed_k_network_is_built_from_seed_k_alone():
    a3 = agent(seeds=(3,))
    a5 = agent(seeds=(0, 1, 2, 3, 4))
    for p, q in zip(a3.network(0).parameters(), a5.network(3).parameters()):
        assert torch.equal(p, q)
    assert not torch.equal(a5.network(0).shared.weight, a5.network(3).shared.weight)


def test_agent_network_matches_stacked_q_values():
    ag = agent(seeds=(0, 1, 2))
    obs = np.random.default_rng(0).normal(size=(3, OBS_DIM)).astype(np.float32)
    q = ag.q_values(obs)
    assert q.shape == (3, N_ACTIONS)
    for k in range(3):
        net = ag.network(k)
        assert isinstance(net, DuelingQNetwork)
        with torch.no_grad():
            np.testing.assert_allclose(net(torch.from_numpy(obs[k:k + 1]))[0].numpy(), q[k],
                                       rtol=1e-5, atol=1e-6)


def test_initial_weights_match_a_seeded_one_seed_network():
    ag = agent(seeds=(7,))
    ref = build_seeded(7, ag.new_network)
    for p, q in zip(ref.parameters(), ag.network(0).parameters()):
        assert torch.equal(p, q)


def test_update_reduces_td_loss_on_a_fixed_batch():
    ag = agent(target_update_every=10_000)  # a fixed target: plain regression
    batch = fixed_batch(2)
    losses = [ag.update(*batch) for _ in range(60)]
    assert losses[0].shape == (2,)
    assert (losses[-1] < 0.5 * losses[0]).all()
    assert ag.gradient_steps == 60


def test_update_of_one_seed_ignores_the_other_seeds_batch():
    a, b = agent(seeds=(0, 1)), agent(seeds=(0, 1))
    batch = fixed_batch(2)
    other = list(fixed_batch(2, seed=1))
    changed = [x.copy() for x in batch]
    for x, y in zip(changed, other):
        x[1] = y[1]  # seed 1's batch differs, seed 0's is the same
    for _ in range(5):
        a.update(*batch)
        b.update(*changed)
    for p, q in zip(a.network(0).parameters(), b.network(0).parameters()):
        torch.testing.assert_close(p, q, atol=1e-6, rtol=1e-6)
    assert not torch.equal(a.network(1).shared.weight, b.network(1).shared.weight)


@pytest.mark.parametrize("every", [1, 3, 5])
def test_hard_target_copied_exactly_every_n_gradient_steps(every):
    ag = agent(target_update="hard", target_update_every=every)
    assert same(ag.target, ag.online)  # starts as a copy
    batch = fixed_batch(2)
    for step in range(1, 3 * every + 1):
        ag.update(*batch)
        if step % every == 0:
            assert same(ag.target, ag.online), step  # right after a copy step
        else:
            assert not same(ag.target, ag.online), step  # the online net moved on
        assert ag.target_syncs == step // every
    assert ag.target_syncs == 3


def test_target_stays_put_between_copies():
    ag = agent(target_update_every=4)
    batch = fixed_batch(2)
    ag.update(*batch)
    frozen = {n: p.detach().clone() for n, p in ag.target.params.items()}
    for _ in range(2):
        ag.update(*batch)
        assert all(torch.equal(ag.target.params[n], frozen[n]) for n in frozen)


def test_polyak_moves_the_target_by_tau():
    tau = 0.1
    ag = agent(target_update="polyak", polyak_tau=tau)
    batch = fixed_batch(2)
    for step in range(1, 4):
        old = {n: p.detach().clone() for n, p in ag.target.params.items()}
        ag.update(*batch)
        for n, p in ag.target.params.items():
            expected = tau * ag.online.params[n].detach() + (1 - tau) * old[n]
            torch.testing.assert_close(p.detach(), expected, atol=1e-7, rtol=1e-6)
        assert not same(ag.target, ag.online)
        assert ag.target_syncs == step


def test_seed_episodes_sync_reproduces_the_listing():
    """target_sync: seed_episodes copies a seed's target at every update of every N-th episode."""
    ag = agent(target_update_every=20, target_sync="seed_episodes")
    batch = fixed_batch(2)
    before = {n: p.detach().clone() for n, p in ag.target.params.items()}
    ag.update(*batch, episode=np.array([40, 41]))
    for n, p in ag.target.params.items():
        assert torch.equal(p[0], ag.online.params[n][0])  # episode 40: copied
        assert torch.equal(p[1], before[n][1])  # episode 41: untouched
    with pytest.raises(ValueError, match="episode"):
        ag.update(*batch)


def test_select_drops_seeds_and_keeps_training():
    ag = agent(seeds=(0, 1, 2))
    batch = fixed_batch(3)
    ag.update(*batch)
    keep_net = ag.network(2)
    ag.select(np.array([2]))
    assert ag.online.size == 1 and ag.target.size == 1
    for p, q in zip(keep_net.parameters(), ag.network(0).parameters()):
        assert torch.equal(p, q)
    loss = ag.update(*(x[2:3] for x in batch))
    assert loss.shape == (1,)
