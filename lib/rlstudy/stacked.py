"""Seed-stacked networks: S one-seed modules as one stack of weights, applied with bmm.

A stack holds, per layer, ``weight[S, in, out]`` and ``bias[S, 1, out]``; inputs are
``x[S, B, in]``. Seed k's slice is exactly seed k's ordinary module from :mod:`rlstudy.nets`,
and :meth:`Stack.to_module` hands it back as one. Adam is elementwise, so one Adam over
the stack is S independent Adams (:class:`StackedAdam`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import torch
import torch.optim.adam as torch_adam
from torch import nn

from rlstudy.nets import DuelingQNetwork, aggregate

__all__ = ["Stack", "DuelingStack", "PolicyStack", "ValueStack", "build_seeded",
           "StackedAdam", "make_adam"]


def build_seeded(seed: int, factory: Callable[[], nn.Module]) -> nn.Module:
    """Build one module with torch's RNG seeded by ``seed``, leaving the global RNG untouched."""
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        return factory()


def _linear(x: torch.Tensor, w: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """x[S, B, in] @ w[S, in, out] + b[S, 1, out] -> [S, B, out].

    A one-output layer is a product and a sum per row: CPU batched matmul with one output
    column rounds differently with the stack size, which would make a seed's values depend
    on which other seeds share its stack.
    """
    if w.shape[-1] == 1:
        return (x * w.transpose(1, 2)).sum(dim=-1, keepdim=True) + b
    return torch.baddbmm(b, x, w)


class Stack:
    """Named stacked parameters; subclasses define the layers and ``forward``."""

    names: tuple[str, ...] = ()

    def __init__(self, params: dict[str, torch.Tensor], **hyper: object) -> None:
        self.params = {n: nn.Parameter(params[n]) for n in self.names}
        self.hyper = hyper

    # -- construction ------------------------------------------------------------------
    @staticmethod
    def _layers(module: nn.Module) -> dict[str, Any]:
        raise NotImplementedError

    @classmethod
    def from_modules(cls, modules: Sequence[nn.Module], device: torch.device,
                     **hyper: object) -> Stack:
        """Stack S one-seed modules (same shapes) into one stack on ``device``."""
        params: dict[str, torch.Tensor] = {}
        per_module = [cls._layers(m) for m in modules]
        for name in cls.names:
            layer, kind = name.rsplit(".", 1)
            parts = []
            for layers in per_module:
                lin = layers[layer]
                parts.append(lin.weight.detach().T if kind == "w"
                             else lin.bias.detach().unsqueeze(0))
            params[name] = torch.stack(parts).to(device).contiguous()
        return cls(params, **hyper)

    def load_into(self, k: int, module: nn.Module) -> nn.Module:
        """Copy seed k's slice of the stack into a one-seed ``module`` and return it."""
        with torch.no_grad():
            for layer, lin in self._layers(module).items():
                w = self.params[f"{layer}.w"][k].T
                b = self.params[f"{layer}.b"][k, 0]
                if isinstance(lin, (_TwoStreams, _Heads)):
                    lin.copy_(w, b)
                else:
                    lin.weight.copy_(w)
                    lin.bias.copy_(b)
        return module

    # -- stack operations --------------------------------------------------------------
    @property
    def size(self) -> int:
        """S, the number of seeds in the stack."""
        return next(iter(self.params.values())).shape[0]

    def parameters(self) -> list[nn.Parameter]:
        return list(self.params.values())

    def select(self, index: torch.Tensor) -> Stack:
        """A new stack of the seeds at ``index`` (a copy, with its own parameters)."""
        return type(self)({n: p.detach()[index].clone() for n, p in self.params.items()},
                          **self.hyper)

    def clone(self) -> Stack:
        return self.select(torch.arange(self.size, device=self.device))

    @property
    def device(self) -> torch.device:
        return next(iter(self.params.values())).device

    @torch.no_grad()
    def copy_from(self, other: Stack) -> None:
        """Hard update: self <- other."""
        for n, p in self.params.items():
            p.copy_(other.params[n])

    @torch.no_grad()
    def polyak_from(self, other: Stack, tau: float) -> None:
        """Polyak update: self <- tau * other + (1 - tau) * self."""
        for n, p in self.params.items():
            p.lerp_(other.params[n], tau)


class DuelingStack(Stack):
    """S dueling Q-networks, laid out for few, large matmuls.

    ``streams``: the value and advantage hidden layers as one layer (outputs concatenated);
    ``heads``: the value and advantage output layers as one block-diagonal layer,
    weight[S, value_hidden + advantage_hidden, 1 + n_actions] whose off-diagonal blocks
    are zero and stay zero (their gradient is masked; Adam then never moves them).
    """

    names = ("shared.w", "shared.b", "streams.w", "streams.b", "heads.w", "heads.b")

    def __init__(self, params: dict[str, torch.Tensor], aggregation: str = "mean",
                 aggregation_scope: str = "state", value_hidden: int = 256) -> None:
        super().__init__(params, aggregation=aggregation, aggregation_scope=aggregation_scope,
                         value_hidden=value_hidden)
        self.aggregation = aggregation
        self.scope = aggregation_scope
        self.value_hidden = value_hidden
        mask = torch.zeros_like(self.params["heads.w"][:1])
        mask[:, :value_hidden, :1] = 1.0
        mask[:, value_hidden:, 1:] = 1.0
        self.heads_mask = mask  # [1, value_hidden + advantage_hidden, 1 + n_actions]

    @staticmethod
    def _layers(module: nn.Module) -> dict[str, Any]:
        assert isinstance(module, DuelingQNetwork)
        return {"shared": module.shared, "streams": _TwoStreams(module), "heads": _Heads(module)}

    @classmethod
    def from_networks(cls, nets: Sequence[DuelingQNetwork], device: torch.device) -> DuelingStack:
        net = nets[0]
        return cls.from_modules(nets, device, aggregation=net.aggregation,  # type: ignore[return-value]
                                aggregation_scope=net.aggregation_scope,
                                value_hidden=net.value_hidden.out_features)

    def mask_gradients(self) -> None:
        """Zero the gradient of the heads' off-diagonal blocks (call after backward)."""
        grad = self.params["heads.w"].grad
        if grad is not None:
            grad.mul_(self.heads_mask)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """obs[S, B, obs_dim] -> q[S, B, n_actions]."""
        p = self.params
        h = torch.relu_(_linear(obs, p["shared.w"], p["shared.b"]))
        s = torch.relu_(_linear(h, p["streams.w"], p["streams.b"]))
        out = _linear(s, p["heads.w"], p["heads.b"])  # [S, B, 1 + n_actions]
        return aggregate(out[..., :1], out[..., 1:], self.aggregation, self.scope)  # type: ignore[arg-type]


class _TwoStreams:
    """A dueling net's value_hidden and advantage_hidden layers seen as one Linear."""

    def __init__(self, net: DuelingQNetwork) -> None:
        self.net = net

    @property
    def weight(self) -> torch.Tensor:
        """[value_hidden + advantage_hidden, shared_hidden]"""
        return torch.cat([self.net.value_hidden.weight, self.net.advantage_hidden.weight])

    @property
    def bias(self) -> torch.Tensor:
        return torch.cat([self.net.value_hidden.bias, self.net.advantage_hidden.bias])

    def copy_(self, weight: torch.Tensor, bias: torch.Tensor) -> None:
        nv = self.net.value_hidden.out_features
        self.net.value_hidden.weight.copy_(weight[:nv])
        self.net.advantage_hidden.weight.copy_(weight[nv:])
        self.net.value_hidden.bias.copy_(bias[:nv])
        self.net.advantage_hidden.bias.copy_(bias[nv:])


class _Heads:
    """A dueling net's value and advantage output layers seen as one block-diagonal Linear."""

    def __init__(self, net: DuelingQNetwork) -> None:
        self.net = net

    @property
    def weight(self) -> torch.Tensor:
        """[1 + n_actions, value_hidden + advantage_hidden], zero off the diagonal blocks."""
        v, a = self.net.value.weight, self.net.advantage.weight
        top = torch.cat([v, v.new_zeros(1, a.shape[1])], dim=1)
        bottom = torch.cat([a.new_zeros(a.shape[0], v.shape[1]), a], dim=1)
        return torch.cat([top, bottom])

    @property
    def bias(self) -> torch.Tensor:
        return torch.cat([self.net.value.bias, self.net.advantage.bias])

    def copy_(self, weight: torch.Tensor, bias: torch.Tensor) -> None:
        nv = self.net.value.in_features
        self.net.value.weight.copy_(weight[:1, :nv])
        self.net.advantage.weight.copy_(weight[1:, nv:])
        self.net.value.bias.copy_(bias[:1])
        self.net.advantage.bias.copy_(bias[1:])


class _TwoLayerStack(Stack):
    """S one-hidden-layer ReLU MLPs: x[S, B, in] -> [S, B, out]."""

    names = ("hidden.w", "hidden.b", "out.w", "out.b")

    @staticmethod
    def _layers(module: nn.Module) -> dict[str, nn.Linear]:
        return {"hidden": module.hidden, "out": module.out}  # type: ignore[dict-item]

    def mlp(self, obs: torch.Tensor) -> torch.Tensor:
        p = self.params
        return _linear(torch.relu(_linear(obs, p["hidden.w"], p["hidden.b"])),
                       p["out.w"], p["out.b"])


class PolicyStack(_TwoLayerStack):
    """S policy networks: obs[S, B, obs_dim] -> logits[S, B, n_actions]."""

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.mlp(obs)


class ValueStack(_TwoLayerStack):
    """S critics: obs[S, B, obs_dim] -> v[S, B]."""

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.mlp(obs).squeeze(-1)


#: Adam steps a parameter exactly alike whatever the stack size only if every seed's slice
#: is a whole number of vector lanes: torch's fused CPU kernel rounds its scalar tail
#: differently from its vector body. 16 floats covers AVX-512 and AVX2.
ALIGN = 16


class StackedAdam:
    """Adam over stacked parameters: elementwise, so it is S independent Adams.

    A thin wrapper of torch's functional fused Adam without the Optimizer machinery, so its
    state can be sliced when seeds leave the stack (:meth:`select`). A parameter whose
    per-seed size is not a multiple of :data:`ALIGN` is stepped through a zero-padded copy,
    so a seed's update is bit-identical alone or in any stack. All parameters share one
    step count (each gets a gradient at every step).
    """

    def __init__(self, params: list[nn.Parameter], lr: float,
                 betas: tuple[float, float] = (0.9, 0.999), eps: float = 1e-8) -> None:
        self.params = params
        self.lr, self.betas, self.eps = lr, betas, eps
        self.sizes = [p[0].numel() if p.shape[0] else 0 for p in params]  # per seed
        self.padded = [n % ALIGN != 0 for n in self.sizes]
        self.work = [p.new_zeros(p.shape[0], -(-n // ALIGN) * ALIGN) if pad else p
                     for p, n, pad in zip(params, self.sizes, self.padded)]  # [S, n_pad]
        self.work_grad = [w.new_zeros(w.shape) if pad else None
                          for w, pad in zip(self.work, self.padded)]
        self.exp_avg = [torch.zeros_like(w) for w in self.work]
        self.exp_avg_sq = [torch.zeros_like(w) for w in self.work]
        self.steps = [torch.zeros((), dtype=torch.float32, device=p.device) for p in params]

    @property
    def step_count(self) -> int:
        return int(self.steps[0].item()) if self.steps else 0

    def zero_grad(self) -> None:
        for p in self.params:
            p.grad = None

    @torch.no_grad()
    def step(self) -> None:
        """One Adam step on every parameter from its ``.grad`` (all must have one)."""
        grads = []
        for p, n, pad, w, wg in zip(self.params, self.sizes, self.padded, self.work,
                                    self.work_grad):
            if pad:
                w[:, :n].copy_(p.reshape(p.shape[0], n))
                wg[:, :n].copy_(p.grad.reshape(p.shape[0], n))  # type: ignore[union-attr]
                grads.append(wg)
            else:
                grads.append(p.grad)
        torch_adam.adam(
            self.work, grads, self.exp_avg, self.exp_avg_sq, [], self.steps, fused=True,
            amsgrad=False, beta1=self.betas[0], beta2=self.betas[1], lr=self.lr,
            weight_decay=0.0, eps=self.eps, maximize=False)
        for p, n, pad, w in zip(self.params, self.sizes, self.padded, self.work):
            if pad:
                p.copy_(w[:, :n].reshape(p.shape))

    def select(self, params: list[nn.Parameter], index: torch.Tensor) -> StackedAdam:
        """A new Adam for ``params`` (the seeds at ``index``), carrying their state."""
        new = StackedAdam(params, self.lr, self.betas, self.eps)
        new.exp_avg = [m[index].clone() for m in self.exp_avg]
        new.exp_avg_sq = [v[index].clone() for v in self.exp_avg_sq]
        new.steps = [t.clone() for t in self.steps]
        return new


def make_adam(params: list[nn.Parameter], lr: float) -> StackedAdam:
    """One Adam over stacked parameters."""
    return StackedAdam(params, lr)
