"""Seed-stacked Dueling DQN: S agents, one stack of weights, one Adam, one gradient step each."""

from __future__ import annotations

import numpy as np
import torch

from rlstudy.config import DQNConfig
from rlstudy.nets import DuelingQNetwork
from rlstudy.stacked import DuelingStack, build_seeded, make_adam

__all__ = ["DQNAgent", "td_targets"]


def td_targets(reward: torch.Tensor, next_q: torch.Tensor, terminated: torch.Tensor,
               gamma: float) -> torch.Tensor:
    """TD(0) targets y = r + gamma * (1 - terminated) * max_a' Q_target(s', a').

    reward/terminated[S, B], next_q[S, B, n_actions] -> y[S, B]. Truncation (the step cap)
    is not termination: those transitions bootstrap.
    """
    return reward + gamma * (1.0 - terminated) * next_q.amax(dim=-1)


class DQNAgent:
    """S Dueling DQN agents (one per seed) trained as one stack."""

    def __init__(self, cfg: DQNConfig, obs_dim: int, n_actions: int, device: torch.device) -> None:
        self.cfg = cfg
        self.obs_dim = obs_dim
        self.n_actions = n_actions
        self.device = device
        nets = [build_seeded(seed, lambda: self.new_network()) for seed in cfg.seeds]
        # build_seeded returns nn.Module; each is a DuelingQNetwork
        self.online = DuelingStack.from_networks(nets, device)  # type: ignore[arg-type]
        self.target = self.online.clone()
        self.optimizer = make_adam(self.online.parameters(), cfg.learning_rate)
        self.gradient_steps = 0  # per seed; every seed in the stack has taken this many
        self.target_syncs = 0  # hard copies (or Polyak moves) of the target so far

    def new_network(self) -> DuelingQNetwork:
        """A fresh one-seed network with this config's sizes (uses torch's current RNG)."""
        c = self.cfg
        return DuelingQNetwork(self.obs_dim, self.n_actions, c.aggregation, c.shared_hidden,
                               c.value_hidden, c.advantage_hidden, c.aggregation_scope)

    def network(self, k: int) -> DuelingQNetwork:
        """Seed k's (position k in the stack) online network as an ordinary module."""
        return self.online.load_into(k, self.new_network())  # type: ignore[return-value]

    def q_values(self, obs: np.ndarray) -> np.ndarray:
        """obs[S, obs_dim] -> q[S, n_actions] of the online networks.

        On the CPU numpy computes it (:meth:`DuelingStack.act_values`: a seed's values do not
        depend on the stack size); on a GPU the stack's forward does.
        """
        if self.device.type == "cpu":
            return self.online.act_values(obs)
        with torch.no_grad():
            x = torch.from_numpy(obs).to(self.device).unsqueeze(1)
            return self.online.forward(x)[:, 0].cpu().numpy()

    def update(self, obs: np.ndarray, action: np.ndarray, reward: np.ndarray,
               next_obs: np.ndarray, terminated: np.ndarray,
               episode: np.ndarray | None = None) -> np.ndarray:
        """One gradient step per seed on its batch; returns the TD loss per seed, [S].

        obs/next_obs[S, B, obs_dim], action/reward/terminated[S, B]; ``episode[S]`` is each
        seed's current episode index, used only by ``target_sync: seed_episodes``.
        """
        dev = self.device
        obs_t = torch.from_numpy(obs).to(dev)
        next_t = torch.from_numpy(next_obs).to(dev)
        act_t = torch.from_numpy(action).to(dev)
        with torch.no_grad():
            # self.target is a DuelingStack, typed as the base Stack (clone)
            y = td_targets(torch.from_numpy(reward).to(dev), self.target.forward(next_t),  # type: ignore[attr-defined]
                           torch.from_numpy(terminated).to(dev), self.cfg.gamma)
        loss = self.online.td_gradients(obs_t, act_t, y)  # [S]; sets the gradients
        self.optimizer.step()
        self.gradient_steps += 1
        self.sync_target(episode)
        return loss.cpu().numpy()

    @torch.no_grad()
    def sync_target(self, episode: np.ndarray | None = None) -> None:
        """Move the target network after a gradient step, as the config says."""
        c = self.cfg
        if c.target_update == "polyak":
            self.target.polyak_from(self.online, c.polyak_tau)
            self.target_syncs += 1
        elif c.target_sync == "steps":
            if self.gradient_steps % c.target_update_every == 0:
                self.target.copy_from(self.online)
                self.target_syncs += 1
        else:  # the seed's listing: copy at every update of every N-th episode
            if episode is None:
                raise ValueError("target_sync 'seed_episodes' needs each seed's episode index")
            mask = torch.from_numpy(episode % c.target_update_every == 0).to(self.device)
            if bool(mask.any()):
                for name, p in self.target.params.items():
                    p[mask] = self.online.params[name][mask]
                self.target_syncs += 1

    def select(self, index: np.ndarray) -> None:
        """Keep only the seeds at stack positions ``index`` (drops finished seeds)."""
        idx = torch.from_numpy(np.asarray(index, np.int64)).to(self.device)
        # Stack.select returns the stack's own class, typed as the base Stack
        self.online = self.online.select(idx)  # type: ignore[assignment]
        self.target = self.target.select(idx)
        self.optimizer = self.optimizer.select(self.online.parameters(), idx)
