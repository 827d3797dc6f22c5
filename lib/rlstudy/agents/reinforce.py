"""Seed-stacked Monte-Carlo REINFORCE, without or with a learned baseline (critic)."""

from __future__ import annotations

import numpy as np
import torch

from rlstudy.buffers import EpisodeBuffer, discounted_returns
from rlstudy.config import ReinforceConfig
from rlstudy.nets import PolicyNetwork, ValueNetwork
from rlstudy.stacked import PolicyStack, ValueStack, build_seeded, make_adam

__all__ = ["ReinforceAgent", "standardize", "mean_over_steps", "critic_targets"]


def standardize(x: torch.Tensor, mask: torch.Tensor, eps: float = 1e-8) -> torch.Tensor:
    """Per-row (x - mean) / (std + eps) over the masked entries: x, mask[S, T] -> [S, T]."""
    n = mask.sum(dim=1, keepdim=True).clamp(min=1.0)
    mean = (x * mask).sum(dim=1, keepdim=True) / n
    var = ((x - mean).square() * mask).sum(dim=1, keepdim=True) / n
    return (x - mean) / (var.sqrt() + eps) * mask


def mean_over_steps(x: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Per-row mean of x over the masked entries: x, mask[S, T] -> [S] (0 for an empty row)."""
    return (x * mask).sum(dim=1) / mask.sum(dim=1).clamp(min=1.0)


def critic_targets(reward: torch.Tensor, values: torch.Tensor, terminated: torch.Tensor,
                   length: torch.Tensor, gamma: float) -> torch.Tensor:
    """TD(0) targets r_t + gamma * V(s_{t+1}), no bootstrap after a terminal step.

    reward[S, T], values[S, T + 1] (V of every observation, detached), terminated[S] bool,
    length[S] -> targets[S, T]. Only the last step of a terminated episode stops bootstrapping;
    an episode cut at max_steps bootstraps from V(s_T).
    """
    steps = torch.arange(reward.shape[1], device=reward.device)
    last = steps.unsqueeze(0) == (length - 1).unsqueeze(1)
    stop = last & terminated.unsqueeze(1)
    return reward + gamma * values[:, 1:] * (~stop).to(reward.dtype)


class ReinforceAgent:
    """S REINFORCE agents (one per seed): a policy stack and, with a baseline, a critic stack."""

    def __init__(self, cfg: ReinforceConfig, obs_dim: int, n_actions: int,
                 device: torch.device) -> None:
        self.cfg = cfg
        self.obs_dim = obs_dim
        self.n_actions = n_actions
        self.device = device
        policies, critics = [], []
        for seed in cfg.seeds:  # weights seeded before they are built (the seed's bug 6)
            pair = build_seeded(seed, lambda: _Pair(self.new_policy(), self.new_critic()))
            policies.append(pair.policy)
            critics.append(pair.critic)
        # build_seeded returns nn.Module, so pair.policy types as Tensor | Module
        self.policy = PolicyStack.from_modules(policies, device)  # type: ignore[arg-type]
        self.policy_optimizer = make_adam(self.policy.parameters(), cfg.learning_rate)
        self.critic: ValueStack | None = None
        if cfg.baseline:
            # from_modules is typed to return the base Stack; pair.critic as Tensor | Module
            self.critic = ValueStack.from_modules(critics, device)  # type: ignore[assignment,arg-type]
            # self.critic is the ValueStack just built
            self.critic_optimizer = make_adam(self.critic.parameters(), cfg.critic_learning_rate)  # type: ignore[union-attr]

    def new_policy(self) -> PolicyNetwork:
        return PolicyNetwork(self.obs_dim, self.n_actions, self.cfg.policy_hidden)

    def new_critic(self) -> ValueNetwork:
        return ValueNetwork(self.obs_dim, self.cfg.critic_hidden)

    def policy_network(self, k: int) -> PolicyNetwork:
        """Seed k's policy as an ordinary module."""
        return self.policy.load_into(k, self.new_policy())  # type: ignore[return-value]

    def actor(self) -> NumpyPolicy:
        """A numpy snapshot of the current policies, for acting within one episode."""
        return NumpyPolicy({n: p.detach().cpu().numpy().copy()
                            for n, p in self.policy.params.items()})

    def update(self, episodes: EpisodeBuffer) -> dict[str, np.ndarray]:
        """One policy step (and one critic step) per seed on its finished episode.

        Returns per-seed diagnostics: entropy[S] (the mean over the episode's states of the
        entropy of the policy that played it, in nats), actor_loss[S] and, with a baseline,
        critic_loss[S]. With ``entropy_coef`` > 0 the actor's loss subtracts that coefficient
        times the entropy summed over the episode's steps.
        """
        c, dev = self.cfg, self.device
        # pad to max_steps, not to the longest episode in the stack: the sums' rounding
        # must not depend on the other seeds' episode lengths
        T = episodes.action.shape[1]
        obs = torch.from_numpy(episodes.obs[:, : T + 1]).to(dev)
        action = torch.from_numpy(episodes.action[:, :T]).to(dev)
        reward_np = episodes.reward[:, :T]
        mask = torch.from_numpy(episodes.mask()[:, :T]).to(dev)
        length = torch.from_numpy(episodes.length).to(dev)
        ret = torch.from_numpy(discounted_returns(reward_np, episodes.length, c.gamma)).to(dev)
        # [S, T, A]; self.policy is a PolicyStack, typed as the base Stack (from_modules)
        logp_all = torch.log_softmax(self.policy.forward(obs[:, :T]), dim=-1)  # type: ignore[attr-defined]
        logp = logp_all.gather(-1, action.unsqueeze(-1)).squeeze(-1)  # [S, T]
        entropy = -(logp_all.exp() * logp_all).sum(dim=-1)  # [S, T], of the policy that acted
        out: dict[str, np.ndarray] = {
            "entropy": mean_over_steps(entropy.detach(), mask).cpu().numpy()}
        weight = ret
        critic_loss = None
        if self.critic is not None:
            values = self.critic.forward(obs)  # [S, T + 1]
            weight = ret - values[:, :T].detach()  # the baseline carries no actor gradient
            if c.critic_trained:
                if c.critic_target == "td0":
                    target = critic_targets(torch.from_numpy(reward_np).to(dev), values.detach(),
                                            torch.from_numpy(episodes.terminated).to(dev),
                                            length, c.gamma)
                else:
                    target = ret
                n = mask.sum(dim=1).clamp(min=1.0)
                critic_loss = ((values[:, :T] - target).square() * mask).sum(dim=1) / n
        if c.normalize and self.critic is not None and c.baseline_scale == "raw":
            weight = standardize(ret, mask) - values[:, :T].detach()  # the original's listing
        elif c.normalize:
            weight = standardize(weight, mask)
        actor_loss = -(logp * weight * mask).sum(dim=1)  # [S]
        if c.entropy_coef:  # a bonus for spread-out policies; 0 leaves the loss as it was
            actor_loss = actor_loss - c.entropy_coef * (entropy * mask).sum(dim=1)
        self.policy_optimizer.zero_grad()
        total = actor_loss.sum()
        if critic_loss is not None:
            self.critic_optimizer.zero_grad()
            total = total + critic_loss.sum()
        total.backward()
        self.policy_optimizer.step()
        if critic_loss is not None:
            self.critic_optimizer.step()
            out["critic_loss"] = critic_loss.detach().cpu().numpy()
        out["actor_loss"] = actor_loss.detach().cpu().numpy()
        return out


class NumpyPolicy:
    """Stacked policy weights as numpy arrays: cheap per-step acting without autograd."""

    def __init__(self, params: dict[str, np.ndarray]) -> None:
        self.w1, self.b1 = params["hidden.w"], params["hidden.b"]  # [S, d, h], [S, 1, h]
        self.w2, self.b2 = params["out.w"], params["out.b"]  # [S, h, A], [S, 1, A]

    def logits(self, obs: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """obs[n, d] for the seeds at stack rows ``rows`` -> logits[n, A]."""
        x = obs[:, None, :]
        h = np.maximum(np.matmul(x, self.w1[rows]) + self.b1[rows], 0.0)
        return (np.matmul(h, self.w2[rows]) + self.b2[rows])[:, 0]

    def sample(self, obs: np.ndarray, rows: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Sample a ~ softmax(logits) by inverse CDF with one uniform per row: u[n] -> a[n]."""
        z = self.logits(obs, rows).astype(np.float64)
        e = np.exp(z - z.max(axis=-1, keepdims=True))
        cdf = np.cumsum(e, axis=-1)
        return (u[:, None] * cdf[:, -1:] >= cdf[:, :-1]).sum(axis=-1).astype(np.int64)


class _Pair(torch.nn.Module):
    """A policy and its critic built one after the other under one seeded RNG."""

    def __init__(self, policy: PolicyNetwork, critic: ValueNetwork) -> None:
        super().__init__()
        self.policy = policy
        self.critic = critic
