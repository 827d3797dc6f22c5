"""rlstudy.agents.reinforce: critic targets, the trained and detached baseline (bug 4)."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from rlstudy.agents.reinforce import (
    NumpyPolicy,
    ReinforceAgent,
    critic_targets,
    mean_over_steps,
    standardize,
)
from rlstudy.buffers import EpisodeBuffer, discounted_returns
from rlstudy.config import make_config
from rlstudy.stacked import build_seeded

CPU = torch.device("cpu")
OBS_DIM, N_ACTIONS, T = 4, 2, 12


def agent(seeds=(0, 1), **fields) -> ReinforceAgent:
    raw = dict(algorithm="reinforce", env="CartPole-v1", seeds=list(seeds), device="cpu",
               baseline=True, policy_hidden=8, critic_hidden=6, learning_rate=1.0e-2,
               critic_learning_rate=1.0e-2, max_steps=T)
    raw.update(fields)
    return ReinforceAgent(make_config(raw), OBS_DIM, N_ACTIONS, CPU)


def fixed_episodes(n_seeds: int = 2, lengths=(12, 7), terminated=(False, True)) -> EpisodeBuffer:
    """Seed k plays lengths[k] steps of random observations, reward 1 per step."""
    rng = np.random.default_rng(0)
    buf = EpisodeBuffer(n_seeds, T, OBS_DIM)
    for k in range(n_seeds):
        buf.start(k, rng.normal(size=OBS_DIM).astype(np.float32))
        for t in range(lengths[k]):
            last = t == lengths[k] - 1
            buf.add(k, int(rng.integers(N_ACTIONS)), 1.0,
                    rng.normal(size=OBS_DIM).astype(np.float32), bool(last and terminated[k]))
    return buf


def snapshot(stack) -> dict[str, torch.Tensor]:
    return {n: p.detach().clone() for n, p in stack.params.items()}


def changed(stack, before) -> bool:
    return any(not torch.equal(stack.params[n].detach(), before[n]) for n in before)


# -- critic_targets / standardize --------------------------------------------------------------

def test_critic_targets_by_hand_terminated_and_truncated():
    reward = torch.tensor([[1.0, 1.0, 1.0], [1.0, 1.0, 1.0], [2.0, 2.0, 0.0]])
    values = torch.tensor([[1.0, 2.0, 3.0, 4.0]] * 3)
    terminated = torch.tensor([True, False, True])
    length = torch.tensor([3, 3, 2])
    y = critic_targets(reward, values, terminated, length, 0.5)
    expected = torch.tensor([
        [1 + 0.5 * 2, 1 + 0.5 * 3, 1.0],  # terminated: the last step does not bootstrap
        [1 + 0.5 * 2, 1 + 0.5 * 3, 1 + 0.5 * 4],  # cut at max_steps: bootstraps from V(s_T)
        [2 + 0.5 * 2, 2.0, 0 + 0.5 * 4],  # terminated at step 1 (step 2 is padding)
    ])
    torch.testing.assert_close(y, expected)


def test_standardize_by_hand_ignores_masked_steps():
    x = torch.tensor([[1.0, 2.0, 3.0, 100.0]])
    mask = torch.tensor([[1.0, 1.0, 1.0, 0.0]])
    z = standardize(x, mask)
    s = (2.0 / 3.0) ** 0.5
    torch.testing.assert_close(z, torch.tensor([[-1 / s, 0.0, 1 / s, 0.0]]))


# -- the agent ---------------------------------------------------------------------------------

def test_seed_k_weights_are_built_from_seed_k_alone():
    a3, a5 = agent(seeds=(3,)), agent(seeds=(0, 1, 2, 3, 4))
    for p, q in zip(a3.policy_network(0).parameters(), a5.policy_network(3).parameters()):
        assert torch.equal(p, q)
    for n in a3.critic.names:
        assert torch.equal(a3.critic.params[n][0], a5.critic.params[n][3])
    assert not torch.equal(a5.policy.params["hidden.w"][0], a5.policy.params["hidden.w"][3])


def test_weights_are_seeded_before_they_are_built():
    """Bug 6: the global torch RNG has no say in the initial weights."""
    torch.manual_seed(0)
    a = agent(seeds=(5,))
    torch.manual_seed(1)
    b = agent(seeds=(5,))
    for n in a.policy.names:
        assert torch.equal(a.policy.params[n], b.policy.params[n])
    ref = build_seeded(5, lambda: a.new_policy())
    for p, q in zip(ref.parameters(), a.policy_network(0).parameters()):
        assert torch.equal(p, q)


def test_no_critic_without_baseline():
    ag = agent(baseline=False)
    assert ag.critic is None
    out = ag.update(fixed_episodes())
    assert set(out) == {"actor_loss", "entropy"} and out["actor_loss"].shape == (2,)


def test_numpy_actor_matches_the_policy_network():
    ag = agent(seeds=(0, 1, 2))
    obs = np.random.default_rng(1).normal(size=(2, OBS_DIM)).astype(np.float32)
    rows = np.array([2, 0])
    logits = ag.actor().logits(obs, rows)
    for j, k in enumerate(rows):
        with torch.no_grad():
            ref = ag.policy_network(int(k))(torch.from_numpy(obs[j:j + 1]))[0].numpy()
        np.testing.assert_allclose(logits[j], ref, rtol=1e-5, atol=1e-6)


def test_numpy_actor_samples_by_inverse_cdf():
    zeros = {"hidden.w": np.zeros((1, 2, 3), np.float32),
             "hidden.b": np.zeros((1, 1, 3), np.float32),
             "out.w": np.zeros((1, 3, 4), np.float32),
             # probs 1/8 1/8 2/8 4/8
             "out.b": np.log(np.array([[[1.0, 1.0, 2.0, 4.0]]], np.float32))}
    pol = NumpyPolicy(zeros)
    obs = np.zeros((5, 2), np.float32)
    a = pol.sample(obs, np.zeros(5, np.int64), np.array([0.0, 0.13, 0.26, 0.49, 0.51]))
    np.testing.assert_array_equal(a, [0, 1, 2, 2, 3])


def test_actor_snapshot_does_not_follow_later_updates():
    ag = agent()
    actor = ag.actor()
    obs = np.zeros((2, OBS_DIM), np.float32)
    before = actor.logits(obs, np.arange(2)).copy()
    ag.update(fixed_episodes())
    np.testing.assert_array_equal(actor.logits(obs, np.arange(2)), before)
    assert not np.allclose(ag.actor().logits(obs, np.arange(2)), before)


@pytest.mark.parametrize("critic_target", ["td0", "mc"])
def test_critic_weights_change_and_its_loss_falls_on_a_fixed_batch(critic_target):
    # gamma 0.5: TD(0) chases its own bootstrap; with gamma near 1 its loss first grows on a
    # fixed batch (measured: x7 after 100 updates) before it falls.
    ag = agent(critic_target=critic_target, gamma=0.5)
    buf = fixed_episodes()
    before = snapshot(ag.critic)
    losses = np.array([ag.update(buf)["critic_loss"] for _ in range(150)])  # [updates, S]
    assert losses.shape == (150, 2)
    assert changed(ag.critic, before)
    # measured: the last 10 average about 1% of the first 3, for both seeds and targets
    assert (losses[-10:].mean(axis=0) < 0.2 * losses[:3].mean(axis=0)).all()


def test_critic_gradient_is_the_critic_loss_gradient_only():
    """No actor gradient reaches the critic: after an update, the critic's .grad equals the
    gradient of its own TD loss computed by hand from the same (pre-update) weights."""
    ag = agent()
    buf = fixed_episodes()
    p = {n: t.detach().clone().requires_grad_(True) for n, t in ag.critic.params.items()}
    Tm = int(buf.length.max())
    obs = torch.from_numpy(buf.obs[:, : Tm + 1])
    h = torch.relu(torch.baddbmm(p["hidden.b"], obs, p["hidden.w"]))
    values = torch.baddbmm(p["out.b"], h, p["out.w"]).squeeze(-1)  # [S, T + 1]
    mask = torch.from_numpy(buf.mask()[:, :Tm])
    target = critic_targets(torch.from_numpy(buf.reward[:, :Tm]), values.detach(),
                            torch.from_numpy(buf.terminated), torch.from_numpy(buf.length),
                            ag.cfg.gamma)
    loss = (((values[:, :Tm] - target).square() * mask).sum(1) / mask.sum(1)).sum()
    expected = torch.autograd.grad(loss, list(p.values()))
    ag.update(buf)
    for (n, t), g in zip(ag.critic.params.items(), expected):
        assert t.grad is not None
        torch.testing.assert_close(t.grad, g, atol=1e-6, rtol=1e-5, msg=n)


def test_untrained_critic_gets_no_gradient_and_never_moves():
    """critic_trained=False (the seed's bug 4): the baseline is used but never learns; the actor's
    loss alone sends it no gradient, while the policy does learn."""
    ag = agent(critic_trained=False)
    buf = fixed_episodes()
    critic_before, policy_before = snapshot(ag.critic), snapshot(ag.policy)
    for _ in range(5):
        out = ag.update(buf)
        assert "critic_loss" not in out
        for t in ag.critic.params.values():
            assert t.grad is None or not t.grad.any()
    assert not changed(ag.critic, critic_before)
    assert changed(ag.policy, policy_before)


def test_raw_baseline_scale_subtracts_v_from_standardised_returns():
    """The original's defect 4b: weight = standardise(G) - V (V raw), where ours standardises
    G - V. Checked on the actor's gradient against the two formulas by hand."""
    buf = fixed_episodes()
    T_ = buf.action.shape[1]
    grads = {}
    for scale in ("matched", "raw"):
        ag = agent(critic_trained=False, baseline_scale=scale)
        obs = torch.from_numpy(buf.obs[:, : T_ + 1])
        mask = torch.from_numpy(buf.mask()[:, :T_])
        ret = torch.from_numpy(discounted_returns(buf.reward[:, :T_], buf.length, ag.cfg.gamma))
        with torch.no_grad():
            v = ag.critic.forward(obs)[:, :T_]
        weight = standardize(ret, mask) - v if scale == "raw" else standardize(ret - v, mask)
        p = {n: t.detach().clone().requires_grad_(True) for n, t in ag.policy.params.items()}
        h = torch.relu(obs[:, :T_] @ p["hidden.w"] + p["hidden.b"])
        logp = torch.log_softmax(h @ p["out.w"] + p["out.b"], dim=-1)
        logp = logp.gather(-1, torch.from_numpy(buf.action[:, :T_]).unsqueeze(-1)).squeeze(-1)
        loss = -(logp * weight * mask).sum()
        expected = torch.autograd.grad(loss, list(p.values()))
        ag.policy_optimizer.step = lambda: None  # keep the gradient, skip the step
        ag.update(buf)
        for (n, t), g in zip(ag.policy.params.items(), expected):
            torch.testing.assert_close(t.grad, g, atol=1e-5, rtol=1e-4, msg=n)
        grads[scale] = ag.policy.params["out.w"].grad.clone()
    assert not torch.allclose(grads["matched"], grads["raw"])


def test_baseline_changes_the_policy_update():
    with_b, without = agent(baseline=True), agent(baseline=False)
    buf = fixed_episodes()
    with_b.update(buf)
    without.update(buf)
    assert not torch.equal(with_b.policy.params["out.w"], without.policy.params["out.w"])


def test_policy_gradient_raises_the_probability_of_rewarded_actions():
    """One episode of action 0 with positive returns: pi(0|s) goes up at those states."""
    ag = agent(seeds=(0,), baseline=False, normalize=False)
    buf = EpisodeBuffer(1, T, OBS_DIM)
    rng = np.random.default_rng(0)
    states = rng.normal(size=(4, OBS_DIM)).astype(np.float32)
    buf.start(0, states[0])
    for t in range(3):
        buf.add(0, 0, 1.0, states[t + 1], t == 2)
    rows = np.zeros(3, np.int64)

    def p0() -> np.ndarray:
        z = ag.actor().logits(states[:3], rows)
        return np.exp(z[:, 0]) / np.exp(z).sum(axis=1)

    before = p0()
    for _ in range(3):
        ag.update(buf)
    assert (p0() > before).all()


def test_a_seeds_update_does_not_depend_on_the_other_seeds_episode_length():
    """Seed 0 plays the same episode in both stacks; only seed 1's episode length differs.
    Seed 0's new weights must be identical: a seed's update is a function of its own episode."""
    short, long_ = fixed_episodes(lengths=(7, 3)), fixed_episodes(lengths=(7, 12))
    np.testing.assert_array_equal(short.obs[0], long_.obs[0])
    a, b = agent(), agent()
    for _ in range(3):
        a.update(short)
        b.update(long_)
    for stack_a, stack_b in ((a.policy, b.policy), (a.critic, b.critic)):
        for n in stack_a.names:
            assert torch.equal(stack_a.params[n][0], stack_b.params[n][0]), n


# -- entropy: the diagnostic and the bonus ------------------------------------------------------

def test_mean_over_steps_by_hand():
    x = torch.tensor([[1.0, 3.0, 100.0], [2.0, 0.0, 0.0], [5.0, 5.0, 5.0]])
    mask = torch.tensor([[1.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    assert mean_over_steps(x, mask).tolist() == [2.0, 2.0, 0.0]


def test_the_recorded_entropy_is_that_of_the_policy_that_acted():
    """update() reports, per seed, the mean over the episode's states of the entropy of the
    softmax policy before the update: here computed by hand from the actor's logits."""
    ag = agent(seeds=(0, 1), baseline=False)
    buf = fixed_episodes()
    z = np.concatenate([ag.actor().logits(buf.obs[k, : buf.length[k]],
                                          np.full(buf.length[k], k)) for k in (0, 1)])
    p = np.exp(z - z.max(axis=1, keepdims=True))
    p /= p.sum(axis=1, keepdims=True)
    h = -(p * np.log(p)).sum(axis=1)
    expected = [h[: buf.length[0]].mean(), h[buf.length[0]:].mean()]
    got = ag.update(buf)["entropy"]
    np.testing.assert_allclose(got, expected, rtol=1e-5)
    assert (0 < got).all() and (got <= np.log(N_ACTIONS) + 1e-6).all()


def test_entropy_of_known_logits():
    """Uniform logits carry log(A) nats; a near-deterministic policy almost none."""
    ag = agent(seeds=(0,), baseline=False)
    with torch.no_grad():
        for name in ("out.w", "out.b"):
            ag.policy.params[name].zero_()
    buf = fixed_episodes(n_seeds=1, lengths=(5,), terminated=(True,))
    assert ag.update(buf)["entropy"][0] == pytest.approx(np.log(N_ACTIONS), abs=1e-6)
    with torch.no_grad():
        ag.policy.params["out.w"].zero_()
        ag.policy.params["out.b"][..., 0] = 30.0
        ag.policy.params["out.b"][..., 1] = 0.0
    assert ag.update(buf)["entropy"][0] < 1e-9


@pytest.mark.parametrize("baseline", [False, True])
def test_an_entropy_bonus_of_zero_is_plain_reinforce_and_a_bonus_raises_entropy(baseline):
    buf = fixed_episodes()
    plain, zero = agent(baseline=baseline), agent(baseline=baseline, entropy_coef=0.0)
    plain.update(buf)
    zero.update(buf)
    assert all(torch.equal(plain.policy.params[n], zero.policy.params[n])
               for n in plain.policy.params)
    low, high = agent(baseline=baseline), agent(baseline=baseline, entropy_coef=5.0)
    for _ in range(5):
        h_low, h_high = low.update(buf)["entropy"], high.update(buf)["entropy"]
    assert (h_high > h_low).all()
