"""Seed-stacked networks: S one-seed modules as one stack of weights, applied with bmm.

A stack holds, per layer, ``weight[S, in, out]`` and ``bias[S, 1, out]``; inputs are
``x[S, B, in]``. Seed k's slice is exactly seed k's ordinary module from :mod:`rlstudy.nets`,
and :meth:`Stack.to_module` hands it back as one. Adam is elementwise, so one Adam over
the stack is S independent Adams (:func:`make_adam`, :func:`select_adam`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import torch
from torch import nn

from rlstudy.nets import DuelingQNetwork, aggregate

__all__ = ["Stack", "DuelingStack", "PolicyStack", "ValueStack", "build_seeded",
           "make_adam", "select_adam"]


def build_seeded(seed: int, factory: Callable[[], nn.Module]) -> nn.Module:
    """Build one module with torch's RNG seeded by ``seed``, leaving the global RNG untouched."""
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        return factory()


def _linear(x: torch.Tensor, w: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """x[S, B, in] @ w[S, in, out] + b[S, 1, out] -> [S, B, out]."""
    return torch.baddbmm(b, x, w)


class Stack:
    """Named stacked parameters; subclasses define the layers and ``forward``."""

    names: tuple[str, ...] = ()

    def __init__(self, params: dict[str, torch.Tensor], **hyper: object) -> None:
        self.params = {n: nn.Parameter(params[n]) for n in self.names}
        self.hyper = hyper

    # -- construction ------------------------------------------------------------------
    @staticmethod
    def _layers(module: nn.Module) -> dict[str, nn.Linear]:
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
                if isinstance(lin, _TwoStreams):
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
    """S dueling Q-networks; the value and advantage hidden layers are one 2-stream matmul."""

    names = ("shared.w", "shared.b", "streams.w", "streams.b",
             "value.w", "value.b", "advantage.w", "advantage.b")

    def __init__(self, params: dict[str, torch.Tensor], aggregation: str = "mean",
                 aggregation_scope: str = "state", value_hidden: int = 256) -> None:
        super().__init__(params, aggregation=aggregation, aggregation_scope=aggregation_scope,
                         value_hidden=value_hidden)
        self.aggregation = aggregation
        self.scope = aggregation_scope
        self.value_hidden = value_hidden

    @staticmethod
    def _layers(module: nn.Module) -> dict[str, nn.Linear]:
        assert isinstance(module, DuelingQNetwork)
        return {"shared": module.shared, "streams": _TwoStreams(module),
                "value": module.value, "advantage": module.advantage}

    @classmethod
    def from_networks(cls, nets: Sequence[DuelingQNetwork], device: torch.device) -> DuelingStack:
        net = nets[0]
        return cls.from_modules(nets, device, aggregation=net.aggregation,  # type: ignore[return-value]
                                aggregation_scope=net.aggregation_scope,
                                value_hidden=net.value_hidden.out_features)

    def heads(self) -> tuple[torch.Tensor, torch.Tensor]:
        """The value and advantage output layers as one block-diagonal layer.

        weight[S, value_hidden + advantage_hidden, 1 + n_actions], bias[S, 1, 1 + n_actions]:
        one matmul instead of two, and no slicing of the wide hidden activations.
        """
        p = self.params
        wv, wa = p["value.w"], p["advantage.w"]
        top = torch.cat([wv, wv.new_zeros(wv.shape[0], wv.shape[1], wa.shape[2])], dim=2)
        bottom = torch.cat([wa.new_zeros(wa.shape[0], wa.shape[1], 1), wa], dim=2)
        return torch.cat([top, bottom], dim=1), torch.cat([p["value.b"], p["advantage.b"]], dim=2)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """obs[S, B, obs_dim] -> q[S, B, n_actions]."""
        p = self.params
        h = torch.relu_(_linear(obs, p["shared.w"], p["shared.b"]))
        s = torch.relu_(_linear(h, p["streams.w"], p["streams.b"]))
        w, b = self.heads()
        out = _linear(s, w, b)
        return aggregate(out[..., :1], out[..., 1:], self.aggregation, self.scope)  # type: ignore[arg-type]


class _TwoStreams:
    """The value_hidden and advantage_hidden layers seen as one Linear (out = concat)."""

    def __init__(self, net: DuelingQNetwork) -> None:
        self.net = net

    @property
    def weight(self) -> torch.Tensor:
        return torch.cat([self.net.value_hidden.weight, self.net.advantage_hidden.weight])

    @property
    def bias(self) -> torch.Tensor:
        return torch.cat([self.net.value_hidden.bias, self.net.advantage_hidden.bias])

    def copy_(self, weight: torch.Tensor, bias: torch.Tensor) -> None:
        """weight[out_v + out_a, in], bias[out_v + out_a] -> the two layers."""
        nv = self.net.value_hidden.out_features
        self.net.value_hidden.weight.copy_(weight[:nv])
        self.net.advantage_hidden.weight.copy_(weight[nv:])
        self.net.value_hidden.bias.copy_(bias[:nv])
        self.net.advantage_hidden.bias.copy_(bias[nv:])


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


def make_adam(params: list[nn.Parameter], lr: float) -> torch.optim.Adam:
    """One Adam over stacked parameters (fused where the device supports it)."""
    return torch.optim.Adam(params, lr=lr, fused=True)


def select_adam(old: torch.optim.Adam, old_params: list[nn.Parameter],
                new_params: list[nn.Parameter], index: torch.Tensor) -> torch.optim.Adam:
    """A new Adam for ``new_params`` (= ``old_params[:][index]``) carrying the sliced state."""
    lr = old.param_groups[0]["lr"]
    new = make_adam(new_params, lr)
    for p_old, p_new in zip(old_params, new_params):
        state = old.state.get(p_old)
        if not state:
            continue
        new.state[p_new] = {
            "step": state["step"].clone(),
            "exp_avg": state["exp_avg"][index].clone(),
            "exp_avg_sq": state["exp_avg_sq"][index].clone(),
        }
    return new

