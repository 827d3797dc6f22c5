"""rlstudy.nets: the one-seed networks; the dueling head aggregates per state (bug 1)."""

from __future__ import annotations

import pytest
import torch

from rlstudy.nets import DuelingQNetwork, PolicyNetwork, ValueNetwork, aggregate

OBS_DIM, N_ACTIONS = 4, 3


def dueling(aggregation: str, scope: str = "state", seed: int = 0) -> DuelingQNetwork:
    torch.manual_seed(seed)
    return DuelingQNetwork(OBS_DIM, N_ACTIONS, aggregation, shared_hidden=8, value_hidden=16,
                           advantage_hidden=16, aggregation_scope=scope)


def batch(n: int = 5, seed: int = 1) -> torch.Tensor:
    return torch.randn(n, OBS_DIM, generator=torch.Generator().manual_seed(seed))


# -- aggregate(), by hand -------------------------------------------------------------------

def test_aggregate_mean_by_hand():
    v = torch.tensor([[1.0], [0.0]])
    a = torch.tensor([[1.0, 2.0, 3.0], [0.0, 0.0, 6.0]])
    q = aggregate(v, a, "mean")
    assert torch.equal(q, torch.tensor([[0.0, 1.0, 2.0], [-2.0, -2.0, 4.0]]))


def test_aggregate_max_by_hand():
    v = torch.tensor([[1.0], [0.0]])
    a = torch.tensor([[1.0, 2.0, 3.0], [0.0, 0.0, 6.0]])
    q = aggregate(v, a, "max")
    assert torch.equal(q, torch.tensor([[-1.0, 0.0, 1.0], [-6.0, -6.0, 0.0]]))


def test_aggregate_batch_scope_reproduces_the_seed_bug_by_hand():
    v = torch.tensor([[1.0], [0.0]])
    a = torch.tensor([[1.0, 2.0, 3.0], [0.0, 0.0, 6.0]])
    # one mean over the whole batch: (6 + 6) / 6 = 2; one max: 6
    assert torch.equal(aggregate(v, a, "mean", "batch"),
                       torch.tensor([[0.0, 1.0, 2.0], [-2.0, -2.0, 4.0]]))
    assert torch.equal(aggregate(v, a, "max", "batch"),
                       torch.tensor([[-4.0, -3.0, -2.0], [-6.0, -6.0, 0.0]]))


def test_aggregate_rejects_unknown_aggregation():
    with pytest.raises(ValueError, match="aggregation"):
        aggregate(torch.zeros(1, 1), torch.zeros(1, 2), "sum")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="aggregation"):
        DuelingQNetwork(OBS_DIM, N_ACTIONS, "sum")  # type: ignore[arg-type]


# -- DuelingQNetwork -------------------------------------------------------------------------

@pytest.mark.parametrize("aggregation", ["mean", "max"])
def test_dueling_shapes(aggregation):
    net = dueling(aggregation)
    v, a = net.streams(batch())
    assert v.shape == (5, 1) and a.shape == (5, N_ACTIONS)
    assert net(batch()).shape == (5, N_ACTIONS)


def test_dueling_default_sizes_match_the_seed_architecture():
    net = DuelingQNetwork(OBS_DIM, N_ACTIONS)
    assert net.shared.out_features == 64
    assert net.value_hidden.out_features == 256 and net.advantage_hidden.out_features == 256
    assert net.value.out_features == 1 and net.advantage.out_features == N_ACTIONS
    assert net.aggregation == "mean" and net.aggregation_scope == "state"


def test_type1_mean_over_actions_of_q_minus_v_is_zero_per_state():
    net = dueling("mean")
    obs = batch()
    v, _ = net.streams(obs)
    gap = net(obs) - v
    torch.testing.assert_close(gap.mean(dim=1), torch.zeros(5), atol=1e-6, rtol=0)
    assert gap.abs().max() > 1e-3  # not trivially zero


def test_type2_max_over_actions_of_q_minus_v_is_zero_per_state():
    net = dueling("max")
    obs = batch()
    v, _ = net.streams(obs)
    gap = net(obs) - v
    torch.testing.assert_close(gap.amax(dim=1), torch.zeros(5), atol=1e-6, rtol=0)
    assert gap.min() < -1e-3


@pytest.mark.parametrize("aggregation", ["mean", "max"])
def test_a_states_q_does_not_depend_on_the_other_rows(aggregation):
    net = dueling(aggregation)
    obs = batch()
    other = obs.clone()
    other[1:] = 10.0 * batch(4, seed=7)
    with torch.no_grad():
        q, q_other, q_alone = net(obs)[0], net(other)[0], net(obs[:1])[0]
    torch.testing.assert_close(q_other, q, atol=1e-6, rtol=0)
    torch.testing.assert_close(q_alone, q, atol=1e-6, rtol=0)


@pytest.mark.parametrize("aggregation", ["mean", "max"])
def test_batch_scope_makes_a_states_q_depend_on_the_other_rows(aggregation):
    net = dueling(aggregation, scope="batch")
    obs = batch()
    other = obs.clone()
    other[1:] = 10.0 * batch(4, seed=7)
    with torch.no_grad():
        q, q_other = net(obs)[0], net(other)[0]
    assert (q_other - q).abs().max() > 1e-3


@pytest.mark.parametrize("aggregation", ["mean", "max"])
def test_batch_scope_equals_state_scope_for_one_state(aggregation):
    obs = batch(1)
    with torch.no_grad():
        q_state = dueling(aggregation)(obs)
        q_batch = dueling(aggregation, scope="batch")(obs)
    torch.testing.assert_close(q_batch, q_state, atol=1e-6, rtol=0)


@pytest.mark.parametrize("aggregation", ["mean", "max"])
def test_aggregation_keeps_the_greedy_action_of_the_advantage(aggregation):
    net = dueling(aggregation)
    obs = batch()
    _, a = net.streams(obs)
    assert torch.equal(net(obs).argmax(dim=1), a.argmax(dim=1))


def test_dueling_gradient_reaches_both_streams():
    net = dueling("mean")
    weights = torch.rand(5, N_ACTIONS, generator=torch.Generator().manual_seed(2))
    (net(batch()) * weights).sum().backward()  # a plain sum over actions cancels A's gradient
    for layer in (net.shared, net.value_hidden, net.advantage_hidden, net.value):
        assert layer.weight.grad is not None and layer.weight.grad.abs().sum() > 0


def test_same_torch_seed_same_weights():
    a, b = dueling("mean", seed=3), dueling("mean", seed=3)
    for pa, pb in zip(a.parameters(), b.parameters()):
        assert torch.equal(pa, pb)
    c = dueling("mean", seed=4)
    assert not torch.equal(a.shared.weight, c.shared.weight)


# -- PolicyNetwork / ValueNetwork --------------------------------------------------------------

def test_policy_network_logits_and_distribution():
    torch.manual_seed(0)
    net = PolicyNetwork(OBS_DIM, N_ACTIONS, hidden=8)
    obs = batch()
    logits = net(obs)
    assert logits.shape == (5, N_ACTIONS)
    dist = net.distribution(obs)
    assert dist.batch_shape == (5,)
    torch.testing.assert_close(dist.probs, torch.softmax(logits, dim=-1))
    torch.testing.assert_close(dist.probs.sum(dim=1), torch.ones(5))


def test_policy_network_default_hidden():
    net = PolicyNetwork(OBS_DIM, N_ACTIONS)
    assert net.hidden.out_features == 32 and net.out.out_features == N_ACTIONS


def test_value_network_returns_one_value_per_state():
    torch.manual_seed(0)
    net = ValueNetwork(OBS_DIM)
    assert net.hidden.out_features == 16
    v = net(batch())
    assert v.shape == (5,)
    torch.testing.assert_close(v[0:1], net(batch()[0:1]))


def test_networks_keep_no_state_between_calls():
    net = dueling("max")
    obs = batch()
    with torch.no_grad():
        first = net(obs)
        net(10 * batch(3, seed=9))
        assert torch.equal(net(obs), first)


@pytest.mark.parametrize("aggregation", ["mean", "max"])
@pytest.mark.parametrize("scope", ["state", "batch"])
def test_aggregate_with_actions_on_the_second_last_axis_is_the_transpose(aggregation, scope):
    g = torch.Generator().manual_seed(0)
    value, advantage = torch.randn(2, 5, 1, generator=g), torch.randn(2, 5, 3, generator=g)
    q = aggregate(value, advantage, aggregation, scope)
    q_t = aggregate(value.transpose(1, 2), advantage.transpose(1, 2), aggregation, scope,
                    action_dim=-2)
    torch.testing.assert_close(q_t, q.transpose(1, 2), atol=0, rtol=0)
