"""rlstudy.stacked: seed k's slice of a stack is exactly seed k's ordinary module."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from rlstudy.nets import DuelingQNetwork, PolicyNetwork, ValueNetwork, aggregate
from rlstudy.stacked import (
    DuelingStack,
    PolicyStack,
    ValueStack,
    build_seeded,
    make_adam,
)

CPU = torch.device("cpu")
OBS_DIM, N_ACTIONS, S, B = 4, 3, 3, 6


def duelings(aggregation: str = "mean", scope: str = "state") -> list[DuelingQNetwork]:
    return [build_seeded(s, lambda: DuelingQNetwork(OBS_DIM, N_ACTIONS, aggregation, 8, 16, 12,
                                                    scope)) for s in range(S)]


def policies() -> list[PolicyNetwork]:
    return [build_seeded(s, lambda: PolicyNetwork(OBS_DIM, N_ACTIONS, 8)) for s in range(S)]


def values() -> list[ValueNetwork]:
    return [build_seeded(s, lambda: ValueNetwork(OBS_DIM, 5)) for s in range(S)]


def obs_stack() -> torch.Tensor:
    return torch.randn(S, B, OBS_DIM, generator=torch.Generator().manual_seed(0))


def make_stack(kind: str):
    if kind.startswith("dueling"):
        mods = duelings(kind.split("-")[1])
        return mods, DuelingStack.from_networks(mods, CPU)
    if kind == "policy":
        mods = policies()
        return mods, PolicyStack.from_modules(mods, CPU)
    mods = values()
    return mods, ValueStack.from_modules(mods, CPU)


KINDS = ["dueling-mean", "dueling-max", "policy", "value"]


@pytest.mark.parametrize("kind", KINDS)
def test_stack_forward_slice_equals_the_module(kind):
    mods, stack = make_stack(kind)
    x = obs_stack()
    with torch.no_grad():
        out = stack.forward(x)
        for k, m in enumerate(mods):
            torch.testing.assert_close(out[k], m(x[k]), atol=1e-6, rtol=1e-6)


@pytest.mark.parametrize("kind", KINDS)
def test_load_into_round_trip_is_exact(kind):
    mods, stack = make_stack(kind)
    for k, m in enumerate(mods):
        fresh = type(m)(*_ctor_args(m))
        stack.load_into(k, fresh)
        for (name, p), q in zip(m.named_parameters(), fresh.parameters()):
            assert torch.equal(p, q), (k, name)


def _ctor_args(m):
    if isinstance(m, DuelingQNetwork):
        return (OBS_DIM, N_ACTIONS, m.aggregation, 8, 16, 12, m.aggregation_scope)
    if isinstance(m, PolicyNetwork):
        return (OBS_DIM, N_ACTIONS, 8)
    return (OBS_DIM, 5)


@pytest.mark.parametrize("kind", KINDS)
def test_from_modules_of_load_into_gives_the_same_stack(kind):
    mods, stack = make_stack(kind)
    again = type(stack).from_modules(
        [stack.load_into(k, type(m)(*_ctor_args(m))) for k, m in enumerate(mods)], CPU,
        **stack.hyper)
    for name in stack.names:
        assert torch.equal(again.params[name], stack.params[name]), name


def test_dueling_stack_keeps_aggregation_and_scope():
    stack = DuelingStack.from_networks(duelings("max", "batch"), CPU)
    assert stack.aggregation == "max" and stack.scope == "batch"
    assert stack.size == S


def test_seeds_in_a_stack_do_not_interact():
    """Changing seed 0's inputs leaves seed 1's outputs unchanged."""
    _, stack = make_stack("dueling-mean")
    x = obs_stack()
    y = x.clone()
    y[0] = 100.0
    with torch.no_grad():
        torch.testing.assert_close(stack.forward(y)[1:], stack.forward(x)[1:], atol=0, rtol=0)


def test_build_seeded_is_reproducible_and_leaves_global_rng_alone():
    torch.manual_seed(123)
    before = torch.random.get_rng_state()
    a = build_seeded(5, lambda: torch.nn.Linear(3, 2))
    assert torch.equal(torch.random.get_rng_state(), before)
    b = build_seeded(5, lambda: torch.nn.Linear(3, 2))
    c = build_seeded(6, lambda: torch.nn.Linear(3, 2))
    assert torch.equal(a.weight, b.weight)
    assert not torch.equal(a.weight, c.weight)


def test_select_and_clone_copy():
    _, stack = make_stack("policy")
    sub = stack.select(torch.tensor([2, 0]))
    assert sub.size == 2
    assert torch.equal(sub.params["hidden.w"][0], stack.params["hidden.w"][2])
    assert torch.equal(sub.params["hidden.w"][1], stack.params["hidden.w"][0])
    twin = stack.clone()
    with torch.no_grad():
        twin.params["out.b"].add_(1.0)
    assert not torch.equal(twin.params["out.b"], stack.params["out.b"])  # its own parameters


def test_copy_from_and_polyak_from():
    _, a = make_stack("value")
    b = a.clone()
    with torch.no_grad():
        for p in b.params.values():
            p.add_(1.0)
    old = {n: p.detach().clone() for n, p in a.params.items()}
    a.polyak_from(b, 0.25)
    for n, p in a.params.items():
        torch.testing.assert_close(p, 0.25 * b.params[n] + 0.75 * old[n])
    a.copy_from(b)
    for n, p in a.params.items():
        assert torch.equal(p, b.params[n])


def test_one_adam_over_a_stack_is_independent_adams():
    """Seed 1's step in a stack of 3 equals its step in a stack of 1 with the same grads."""
    _, stack = make_stack("policy")
    solo = stack.select(torch.tensor([1]))
    opt, opt_solo = make_adam(stack.parameters(), 0.1), make_adam(solo.parameters(), 0.1)
    g = torch.Generator().manual_seed(0)
    for _ in range(3):
        grads = {n: torch.randn(p.shape, generator=g) for n, p in stack.params.items()}
        grads["out.b"][0] *= 1000.0  # a huge gradient on seed 0 must not reach seed 1
        for n, p in stack.params.items():
            p.grad = grads[n].clone()
            solo.params[n].grad = grads[n][1:2].clone()
        opt.step()
        opt_solo.step()
    for n in stack.names:
        torch.testing.assert_close(stack.params[n][1:2], solo.params[n], atol=1e-6, rtol=1e-6)


def test_adam_select_continues_each_kept_seed_exactly():
    """Slicing the optimiser when seeds leave the stack keeps the kept seeds' Adam state."""
    _, stack = make_stack("value")
    opt = make_adam(stack.parameters(), 0.1)
    g = torch.Generator().manual_seed(1)
    grads = [{n: torch.randn(p.shape, generator=g) for n, p in stack.params.items()}
             for _ in range(4)]
    for step in range(2):
        for n, p in stack.params.items():
            p.grad = grads[step][n].clone()
        opt.step()
    idx = torch.tensor([2, 0])
    sub = stack.select(idx)
    sub_opt = opt.select(sub.parameters(), idx)
    fresh = stack.select(idx)  # the same seeds with a fresh Adam: must end elsewhere
    fresh_opt = make_adam(fresh.parameters(), 0.1)
    for step in range(2, 4):
        for n, p in stack.params.items():
            p.grad = grads[step][n].clone()
            sub.params[n].grad = grads[step][n][idx].clone()
            fresh.params[n].grad = grads[step][n][idx].clone()
        opt.step()
        sub_opt.step()
        fresh_opt.step()
    assert (fresh.params["hidden.w"] - stack.params["hidden.w"].detach()[idx]).abs().max() > 1e-3
    for n in stack.names:
        # fused Adam rounds an element by its position in the tensor, hence the 1e-7 slack
        torch.testing.assert_close(sub.params[n], stack.params[n].detach()[idx], atol=1e-7,
                                   rtol=1e-6)


def td_batch(seed: int = 0) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """obs[S, B, obs_dim], action[S, B], target[S, B] for a TD step."""
    g = torch.Generator().manual_seed(seed)
    return (torch.randn(S, B, OBS_DIM, generator=g),
            torch.randint(0, N_ACTIONS, (S, B), generator=g), torch.randn(S, B, generator=g))


@pytest.mark.parametrize("training", ["autograd", "td_gradients"])
def test_dueling_heads_off_diagonal_blocks_stay_zero_under_training(training):
    mods, stack = make_stack("dueling-mean")
    opt = make_adam(stack.parameters(), 0.05)
    x, action, target = td_batch()
    for _ in range(5):
        opt.zero_grad()
        if training == "autograd":
            stack.forward(x).square().sum().backward()
            stack.mask_gradients()
        else:
            stack.td_gradients(x, action, target)
        opt.step()
    w = stack.params["heads.w"].detach()  # [S, 1 + A, value_hidden + advantage_hidden]
    assert torch.count_nonzero(w[:, 1:, :16]) == 0 and torch.count_nonzero(w[:, :1, 16:]) == 0
    # and the trained stack still hands out ordinary modules that compute the same Q
    with torch.no_grad():
        out = stack.forward(x)
        for k, m in enumerate(mods):
            m2 = stack.load_into(k, type(m)(*_ctor_args(m)))
            torch.testing.assert_close(out[k], m2(x[k]), atol=1e-5, rtol=1e-5)
            assert not torch.equal(m2.shared.weight, m.shared.weight)  # training moved it


def test_adam_step_of_a_seed_is_bit_identical_whatever_the_stack_size():
    """Seed 3 stepped alone or at position 3 of 5 must end bit-identical (the design: a seed's
    curve is a function of (config, seed) alone). 20 weights per seed: not a multiple of the
    CPU's vector width, so the seed's elements fall in different vector/tail positions."""
    g = torch.Generator().manual_seed(0)
    start = torch.randn(5, 4, 5, generator=g)
    grads = [torch.randn(5, 4, 5, generator=g) for _ in range(120)]
    full, alone = torch.nn.Parameter(start.clone()), torch.nn.Parameter(start[3:4].clone())
    opt_full, opt_alone = make_adam([full], 0.01), make_adam([alone], 0.01)
    for step, grad in enumerate(grads):
        full.grad, alone.grad = grad.clone(), grad[3:4].clone()
        opt_full.step()
        opt_alone.step()
        assert torch.equal(full.detach()[3:4], alone.detach()), f"differs after step {step + 1}"


@pytest.mark.parametrize("kind", KINDS)
def test_stack_forward_of_a_seed_is_bit_identical_whatever_the_stack_size(kind):
    """Seed 2 alone (a stack of 1) and inside a stack of 3 must compute the same bits, on a
    REINFORCE-sized batch (an episode of up to 500 steps), or long runs drift apart."""
    mods, stack = make_stack(kind)
    x = torch.randn(S, 100, OBS_DIM, generator=torch.Generator().manual_seed(3))
    alone = stack.select(torch.tensor([2]))
    with torch.no_grad():
        assert torch.equal(stack.forward(x)[2], alone.forward(x[2:3])[0])


def assert_td_gradients_match_autograd(stack: DuelingStack, x: torch.Tensor,
                                       action: torch.Tensor, target: torch.Tensor
                                       ) -> tuple[torch.Tensor, torch.Tensor]:
    """Check td_gradients' .grad against autograd's masked gradient of the TD loss;
    return (autograd's loss[S], td_gradients' loss[S])."""
    q = stack.forward(x).gather(-1, action.unsqueeze(-1)).squeeze(-1)
    loss = (q - target).square().mean(dim=1)
    loss.sum().backward()
    stack.mask_gradients()
    expected = {n: p.grad.clone() for n, p in stack.params.items()}
    for p in stack.parameters():
        p.grad = None
    got = stack.td_gradients(x, action, target)
    for n, p in stack.params.items():
        torch.testing.assert_close(p.grad, expected[n], atol=1e-6, rtol=1e-5, msg=n)
    return loss.detach(), got


@pytest.mark.parametrize("aggregation", ["mean", "max"])
@pytest.mark.parametrize("scope", ["state", "batch"])
def test_td_gradients_equal_autograd_of_the_td_loss(aggregation, scope):
    """The hand-written backward pass gives autograd's loss and (masked) gradients."""
    stack = DuelingStack.from_networks(duelings(aggregation, scope), CPU)
    x, action, target = td_batch()
    expected, got = assert_td_gradients_match_autograd(stack, x, action, target)
    torch.testing.assert_close(got, expected, atol=1e-6, rtol=1e-6)
    assert torch.count_nonzero(stack.params["heads.w"].grad[:, 1:, :16]) == 0


def test_td_gradients_of_a_seed_are_bit_identical_whatever_the_stack_size():
    """Seed 2's TD gradient alone equals its slice of a stack of 3, bit for bit."""
    stack = DuelingStack.from_networks(duelings("max"), CPU)
    alone = stack.select(torch.tensor([2]))
    x, action, target = td_batch(1)
    stack.td_gradients(x, action, target)
    alone.td_gradients(x[2:3], action[2:3], target[2:3])
    for n in stack.names:
        assert torch.equal(stack.params[n].grad[2:3], alone.params[n].grad), n


@pytest.mark.parametrize("aggregation", ["mean", "max"])
def test_numpy_acting_values_match_the_stack_forward(aggregation):
    """DuelingStack.act_values (numpy, one state per seed) computes the stack's Q."""
    stack = DuelingStack.from_networks(duelings(aggregation), CPU)
    obs = obs_stack()[:, 0]  # [S, obs_dim]
    q = stack.act_values(obs.numpy())
    assert q.shape == (S, N_ACTIONS) and q.dtype == np.float32
    with torch.no_grad():
        np.testing.assert_allclose(q, stack.forward(obs.unsqueeze(1))[:, 0].numpy(),
                                   rtol=1e-5, atol=1e-6)


def test_numpy_acting_values_follow_the_weights_after_adam_steps():
    """act_values keeps numpy views of the weights: after gradient steps (Adam, a padded
    parameter included) they still give the stack's Q, not the first weights'."""
    from rlstudy.stacked import make_adam

    stack = DuelingStack.from_networks(duelings("mean"), CPU)
    obs = obs_stack()[:, 0]
    before = stack.act_values(obs.numpy()).copy()
    adam = make_adam(stack.parameters(), 1e-2)
    x, action, target = td_batch(1)
    for _ in range(3):
        stack.td_gradients(x, action, target)
        adam.step()
    q = stack.act_values(obs.numpy())
    assert not np.array_equal(q, before)
    with torch.no_grad():
        np.testing.assert_allclose(q, stack.forward(obs.unsqueeze(1))[:, 0].numpy(),
                                   rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("n_actions", [2, 3, 5])
@pytest.mark.parametrize("aggregation", ["mean", "max"])
@pytest.mark.parametrize("scope", ["state", "batch"])
def test_numpy_acting_values_aggregate_bit_for_bit_as_torch(n_actions, aggregation, scope):
    """act_values' dueling aggregation (in numpy) rounds exactly as nets.aggregate does on
    the same heads' output, for any action count (a mean of more than 3 terms goes to torch)."""
    nets = [build_seeded(s, lambda: DuelingQNetwork(OBS_DIM, n_actions, aggregation, 8, 16, 12,
                                                    scope)) for s in range(S)]
    stack = DuelingStack.from_networks(nets, CPU)
    w = {n: p.detach().numpy() for n, p in stack.params.items()}
    for obs in torch.randn(20, S, OBS_DIM, generator=torch.Generator().manual_seed(1)).numpy():
        h = np.maximum(np.matmul(w["shared.w"], obs[:, :, None]) + w["shared.b"], 0.0)
        h = np.maximum(np.matmul(w["streams.w"], h) + w["streams.b"], 0.0)
        out = torch.from_numpy(np.matmul(w["heads.w"], h) + w["heads.b"])  # [S, 1 + A, 1]
        expected = aggregate(out[:, :1], out[:, 1:], aggregation, scope, action_dim=-2)
        np.testing.assert_array_equal(stack.act_values(obs), expected[:, :, 0].numpy())


@pytest.mark.parametrize("scope", ["state", "batch"])
def test_td_gradients_share_a_max_tie_evenly_as_autograd_does(scope):
    """All advantages equal: every action ties for the max, as in torch's amax backward."""
    stack = DuelingStack.from_networks(duelings("max", scope), CPU)
    with torch.no_grad():
        for name in ("heads.w", "heads.b"):
            p = stack.params[name]
            p[:, 2:] = p[:, 1:2]  # every advantage row (and bias) equal to the first
    assert_td_gradients_match_autograd(stack, *td_batch(2))
