"""Seed-stacked networks: S one-seed modules as one stack of weights, applied with bmm.

A batch-major stack (the policy and critic) holds, per layer, ``weight[S, in, out]`` and
``bias[S, 1, out]`` and maps ``x[S, B, in]``; the dueling Q-stack is features-first:
``weight[S, out, in]``, ``bias[S, out, 1]``, activations ``[S, features, B]`` (on this CPU
its thin output layer is 4x faster that way). Seed k's slice is exactly seed k's ordinary
module from :mod:`rlstudy.nets`, and :meth:`Stack.load_into` hands it back as one. Adam
is elementwise, so one Adam over the stack is S independent Adams (:class:`StackedAdam`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import torch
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


def _linear_t(x: torch.Tensor, w: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Features-first layer: w[S, out, in] @ x[S, in, B] + b[S, out, 1] -> [S, out, B]."""
    return torch.baddbmm(b, w, x)


class Stack:
    """Named stacked parameters; subclasses define the layers and ``forward``."""

    names: tuple[str, ...] = ()
    #: weight[S, out, in], bias[S, out, 1] (nn.Linear order) if True, else [S, in, out], [S, 1, out]
    features_first = False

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
                if kind == "w":
                    w = lin.weight.detach()  # [out, in]
                    parts.append(w if cls.features_first else w.T)
                else:
                    b = lin.bias.detach()
                    parts.append(b.unsqueeze(-1) if cls.features_first else b.unsqueeze(0))
            params[name] = torch.stack(parts).to(device).contiguous()
        return cls(params, **hyper)

    def load_into(self, k: int, module: nn.Module) -> nn.Module:
        """Copy seed k's slice of the stack into a one-seed ``module`` and return it."""
        with torch.no_grad():
            for layer, lin in self._layers(module).items():
                w = self.params[f"{layer}.w"][k]
                b = self.params[f"{layer}.b"][k]
                w, b = (w, b[:, 0]) if self.features_first else (w.T, b[0])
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
        """The stacked parameters in ``names`` order, each [S, ...] (what Adam steps)."""
        return list(self.params.values())

    def select(self, index: torch.Tensor) -> Stack:
        """A new stack of the seeds at ``index`` (a copy, with its own parameters)."""
        return type(self)({n: p.detach()[index].clone() for n, p in self.params.items()},
                          **self.hyper)

    def clone(self) -> Stack:
        """A copy of the whole stack, with its own parameters."""
        return self.select(torch.arange(self.size, device=self.device))

    @property
    def device(self) -> torch.device:
        """The device the stack's parameters live on."""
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
    """S dueling Q-networks, features-first, laid out for few, large matmuls.

    ``streams``: the value and advantage hidden layers as one layer (outputs concatenated);
    ``heads``: the value and advantage output layers as one block-diagonal layer,
    weight[S, 1 + n_actions, value_hidden + advantage_hidden] whose off-diagonal blocks
    are zero and stay zero (their gradient is masked; Adam then never moves them).
    Training uses :meth:`td_gradients`, a hand-written backward pass (no autograd graph).
    """

    names = ("shared.w", "shared.b", "streams.w", "streams.b", "heads.w", "heads.b")
    features_first = True

    def __init__(self, params: dict[str, torch.Tensor], aggregation: str = "mean",
                 aggregation_scope: str = "state", value_hidden: int = 256) -> None:
        super().__init__(params, aggregation=aggregation, aggregation_scope=aggregation_scope,
                         value_hidden=value_hidden)
        if aggregation not in ("mean", "max"):
            raise ValueError(f"aggregation must be 'mean' or 'max', got {aggregation!r}")
        self.aggregation = aggregation
        self.scope = aggregation_scope
        self.value_hidden = value_hidden
        mask = torch.zeros_like(self.params["heads.w"][:1])
        mask[:, :1, :value_hidden] = 1.0
        mask[:, 1:, value_hidden:] = 1.0
        self.heads_mask = mask  # [1, 1 + n_actions, value_hidden + advantage_hidden]
        self._numpy_views: dict[str, np.ndarray] | None = None  # act_values' (CPU only)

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
        """Zero the heads' off-diagonal gradient blocks (after an autograd backward)."""
        grad = self.params["heads.w"].grad
        if grad is not None:
            grad.mul_(self.heads_mask)

    def _layers_t(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """obs[S, B, obs_dim] -> hidden activations h1[S, shared, B], h2[S, streams, B] and
        the heads' output out[S, 1 + n_actions, B] (row 0 the value, then the advantages)."""
        p = self.params
        h1 = torch.relu_(_linear_t(obs.transpose(1, 2), p["shared.w"], p["shared.b"]))
        h2 = torch.relu_(_linear_t(h1, p["streams.w"], p["streams.b"]))
        return h1, h2, _linear_t(h2, p["heads.w"], p["heads.b"])

    def _q_t(self, out: torch.Tensor) -> torch.Tensor:
        """Heads' output out[S, 1 + n_actions, B] -> q[S, n_actions, B]."""
        return aggregate(out[:, :1], out[:, 1:], self.aggregation,  # type: ignore[arg-type]
                         self.scope, action_dim=-2)  # type: ignore[arg-type]

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """obs[S, B, obs_dim] -> q[S, B, n_actions] (differentiable; a transposed view)."""
        return self._q_t(self._layers_t(obs)[2]).transpose(1, 2)

    def act_values(self, obs: np.ndarray) -> np.ndarray:
        """obs[S, obs_dim] -> q[S, n_actions] with numpy on views of the CPU weights (acting:
        one state per seed, where torch's per-op cost is 4x the arithmetic), the dueling
        aggregation included: it rounds exactly as :func:`rlstudy.nets.aggregate` does."""
        if self._numpy_views is None:  # every update is in place, so the views stay current
            self._numpy_views = {n: p.detach().numpy() for n, p in self.params.items()}
        w = self._numpy_views
        h = np.maximum(np.matmul(w["shared.w"], obs[:, :, None]) + w["shared.b"], 0.0)
        h = np.maximum(np.matmul(w["streams.w"], h) + w["streams.b"], 0.0)
        out = np.matmul(w["heads.w"], h) + w["heads.b"]  # [S, 1 + A, 1]
        value, adv = out[:, :1, 0], out[:, 1:, 0]  # [S, 1], [S, A]; one state: both scopes agree
        if self.aggregation == "max":
            offset = adv.max(axis=1, keepdims=True)
        elif adv.shape[1] <= 3:  # numpy's mean of up to 3 terms rounds as torch's does
            offset = adv.mean(axis=1, keepdims=True)
        else:
            offset = torch.from_numpy(adv).mean(dim=1, keepdim=True).numpy()
        return value + adv - offset

    @torch.no_grad()
    def td_gradients(self, obs: torch.Tensor, action: torch.Tensor,
                     target: torch.Tensor) -> torch.Tensor:
        """Set every parameter's ``.grad`` to that of sum_k loss_k, loss_k the mean over the
        batch of (Q_k(s, a) - y)^2, by a hand-written backward pass; return loss[S].

        obs[S, B, obs_dim], action[S, B] (int64), target y[S, B]. The heads' gradient comes
        masked. Equal to autograd's gradient of :meth:`forward` (ties of a max aggregation
        share the gradient evenly, as torch's amax does).
        """
        p = self.params
        h1, h2, out = self._layers_t(obs)
        adv = out[:, 1:]  # [S, A, B]
        n_actions, batch = adv.shape[1], adv.shape[2]
        act = action.unsqueeze(1)  # [S, 1, B]
        err = self._q_t(out).gather(1, act).squeeze(1) - target  # Q(s, a) - y, [S, B]
        d_qa = err * (2.0 / batch)  # d loss / d Q(s, a), [S, B]
        # Q = V + A - agg(A): dV = dQ(s, a); dA = onehot(a) dQ(s, a) - weights * sum(dQ)
        per_state = self.scope == "state"
        dims: tuple[int, ...] = (1,) if per_state else (1, 2)
        weights: torch.Tensor | float  # d agg(A) / dA: uniform (mean) or the argmax (max)
        if self.aggregation == "mean":
            weights = 1.0 / (n_actions if per_state else n_actions * batch)
        else:
            hit = (adv == adv.amax(dim=dims, keepdim=True)).to(adv.dtype)
            weights = hit / hit.sum(dim=dims, keepdim=True)
        total = d_qa.unsqueeze(1) if per_state else d_qa.sum(dim=1).view(-1, 1, 1)  # sum dQ
        d_out = torch.empty_like(out)  # [S, 1 + A, B]
        d_out[:, 0] = d_qa
        d_adv = d_out[:, 1:]
        d_adv.copy_((weights * total).expand_as(d_adv)).neg_()
        d_adv.scatter_add_(1, act, d_qa.unsqueeze(1))
        grads = {"heads.w": torch.bmm(d_out, h2.transpose(1, 2)).mul_(self.heads_mask),
                 "heads.b": d_out.sum(dim=2, keepdim=True)}
        d_h2 = torch.ops.aten.threshold_backward(torch.bmm(p["heads.w"].transpose(1, 2), d_out),
                                                  h2, 0)
        grads["streams.w"] = torch.bmm(d_h2, h1.transpose(1, 2))
        grads["streams.b"] = d_h2.sum(dim=2, keepdim=True)
        d_h1 = torch.ops.aten.threshold_backward(torch.bmm(p["streams.w"].transpose(1, 2), d_h2),
                                                  h1, 0)
        grads["shared.w"] = torch.bmm(d_h1, obs)
        grads["shared.b"] = d_h1.sum(dim=2, keepdim=True)
        for name, grad in grads.items():
            p[name].grad = grad
        return err.square().mean(dim=1)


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

    A thin wrapper of torch's fused Adam kernel without the Optimizer machinery (one call,
    one shared step count), so its state can be sliced when seeds leave the stack
    (:meth:`select`). A parameter whose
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
        device = params[0].device if params else torch.device("cpu")
        self.step_t = torch.zeros((), dtype=torch.float32, device=device)  # steps taken

    def zero_grad(self) -> None:
        """Drop every parameter's ``.grad``."""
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
                # step needs every .grad; work_grad is a tensor where padded
                wg[:, :n].copy_(p.grad.reshape(p.shape[0], n))  # type: ignore[union-attr,index]
                grads.append(wg)
            else:
                grads.append(p.grad)
        self.step_t.add_(1.0)  # the kernel reads the step count; torch's wrapper adds it first
        torch._fused_adam_(
            # grads holds every .grad, all set (step's precondition)
            self.work, grads, self.exp_avg, self.exp_avg_sq, [], [self.step_t] * len(grads),  # type: ignore[arg-type]
            amsgrad=False, lr=self.lr, beta1=self.betas[0], beta2=self.betas[1],
            weight_decay=0.0, eps=self.eps, maximize=False, grad_scale=None, found_inf=None)
        for p, n, pad, w in zip(self.params, self.sizes, self.padded, self.work):
            if pad:
                p.copy_(w[:, :n].reshape(p.shape))

    def select(self, params: list[nn.Parameter], index: torch.Tensor) -> StackedAdam:
        """A new Adam for ``params`` (the seeds at ``index``), carrying their state."""
        new = StackedAdam(params, self.lr, self.betas, self.eps)
        new.exp_avg = [m[index].clone() for m in self.exp_avg]
        new.exp_avg_sq = [v[index].clone() for v in self.exp_avg_sq]
        new.step_t = self.step_t.clone()
        return new


def make_adam(params: list[nn.Parameter], lr: float) -> StackedAdam:
    """One Adam over stacked parameters."""
    return StackedAdam(params, lr)
