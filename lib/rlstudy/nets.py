"""Ordinary one-seed networks: the contract the stacked agents are checked against."""

from __future__ import annotations

from typing import Literal

import torch
from torch import nn

__all__ = ["aggregate", "DuelingQNetwork", "PolicyNetwork", "ValueNetwork"]

Aggregation = Literal["mean", "max"]
Scope = Literal["state", "batch"]


def aggregate(value: torch.Tensor, advantage: torch.Tensor, aggregation: Aggregation,
              scope: Scope = "state", action_dim: int = -1) -> torch.Tensor:
    """Dueling head: ``Q = V + A - agg(A)``.

    value[..., B, 1], advantage[..., B, n_actions] -> q[..., B, n_actions]; with
    ``action_dim=-2`` the last two axes are swapped (value[..., 1, B], advantage and q
    [..., n_actions, B]). With ``scope="state"`` (correct, Wang et al. 2016 eqs. 8-9) agg
    reduces over actions per state; ``scope="batch"`` reproduces the seed's bug: one
    mean/max over the whole batch.
    """
    dims: tuple[int, ...] = (action_dim,) if scope == "state" else (-2, -1)
    if aggregation == "mean":
        offset = advantage.mean(dim=dims, keepdim=True)
    elif aggregation == "max":
        offset = advantage.amax(dim=dims, keepdim=True)
    else:
        raise ValueError(f"aggregation must be 'mean' or 'max', got {aggregation!r}")
    return value + advantage - offset


class DuelingQNetwork(nn.Module):
    """Shared layer, then value and advantage streams: obs[B, obs_dim] -> q[B, n_actions]."""

    def __init__(self, obs_dim: int, n_actions: int, aggregation: Aggregation = "mean",
                 shared_hidden: int = 64, value_hidden: int = 256, advantage_hidden: int = 256,
                 aggregation_scope: Scope = "state") -> None:
        super().__init__()
        if aggregation not in ("mean", "max"):
            raise ValueError(f"aggregation must be 'mean' or 'max', got {aggregation!r}")
        self.aggregation = aggregation
        self.aggregation_scope = aggregation_scope
        self.shared = nn.Linear(obs_dim, shared_hidden)
        self.value_hidden = nn.Linear(shared_hidden, value_hidden)
        self.advantage_hidden = nn.Linear(shared_hidden, advantage_hidden)
        self.value = nn.Linear(value_hidden, 1)
        self.advantage = nn.Linear(advantage_hidden, n_actions)

    def streams(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """obs[B, obs_dim] -> (value[B, 1], advantage[B, n_actions])."""
        h = torch.relu(self.shared(obs))
        v = self.value(torch.relu(self.value_hidden(h)))
        a = self.advantage(torch.relu(self.advantage_hidden(h)))
        return v, a

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        v, a = self.streams(obs)
        return aggregate(v, a, self.aggregation, self.aggregation_scope)


class PolicyNetwork(nn.Module):
    """One hidden ReLU layer: obs[B, obs_dim] -> logits[B, n_actions]."""

    def __init__(self, obs_dim: int, n_actions: int, hidden: int = 32) -> None:
        super().__init__()
        self.hidden = nn.Linear(obs_dim, hidden)
        self.out = nn.Linear(hidden, n_actions)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.out(torch.relu(self.hidden(obs)))

    def distribution(self, obs: torch.Tensor) -> torch.distributions.Categorical:
        """The policy pi(.|obs) as a Categorical over actions, batch shape [B]."""
        return torch.distributions.Categorical(logits=self(obs))


class ValueNetwork(nn.Module):
    """The critic: obs[B, obs_dim] -> v[B]."""

    def __init__(self, obs_dim: int, hidden: int = 16) -> None:
        super().__init__()
        self.hidden = nn.Linear(obs_dim, hidden)
        self.out = nn.Linear(hidden, 1)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.out(torch.relu(self.hidden(obs))).squeeze(-1)
