"""rlstudy.envs: one env per seed, seeded once (bug 5), truncation apart from termination."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from rlstudy.envs import (
    OPTIMAL_RETURN,
    SeededEnv,
    check_env_id,
    make_envs,
    optimal_return,
    solved_threshold,
    time_limit,
)


def test_known_optimal_returns_and_thresholds():
    assert optimal_return("CartPole-v1") == 500.0
    assert optimal_return("Acrobot-v1") == 0.0
    assert solved_threshold("CartPole-v1") == 475.0
    assert solved_threshold("MountainCar-v0") is None
    with pytest.raises(KeyError, match="optimal_return"):
        optimal_return("MountainCar-v0")


@pytest.mark.parametrize("env_id", ["CartPole-v1", "Acrobot-v1", "MountainCar-v0"])
def test_check_env_id_accepts_discrete_box_envs(env_id):
    assert check_env_id(env_id) is None


@pytest.mark.parametrize(("env_id", "says"), [
    ("Pendulum-v1", "only Discrete"),
    ("MountainCarContinuous-v0", "only Discrete"),
    ("CartPole-v0x", "not registered in gymnasium"),
    ("NoSuchEnv-v1", "not a registered gymnasium env"),
    ("Taxi-v3", "has Taxi-v4"),
])
def test_check_env_id_rejects(env_id, says):
    assert says in check_env_id(env_id)


@pytest.mark.parametrize("env_id", ["CartPole-v1", "Acrobot-v1"])
def test_env_dims(env_id):
    env = SeededEnv(env_id, 0, 10)
    assert (env.obs_dim, env.n_actions) == {"CartPole-v1": (4, 2), "Acrobot-v1": (6, 3)}[env_id]
    obs = env.reset()
    assert obs.shape == (env.obs_dim,) and obs.dtype == np.float32
    env.close()


def rollout(env: SeededEnv, actions) -> list[np.ndarray]:
    out = [env.reset()]
    for a in actions:
        obs, *_ = env.step(a)
        out.append(obs)
    return out


def test_same_seed_same_trajectory_other_seed_other_start():
    a, b, c = SeededEnv("CartPole-v1", 4, 50), SeededEnv("CartPole-v1", 4, 50), \
        SeededEnv("CartPole-v1", 5, 50)
    acts = [0, 1, 1, 0, 1]
    np.testing.assert_array_equal(np.stack(rollout(a, acts)), np.stack(rollout(b, acts)))
    assert not np.array_equal(SeededEnv("CartPole-v1", 4, 5).reset(), c.reset())


def test_seeded_once_so_episodes_start_from_different_states():
    env = SeededEnv("CartPole-v1", 0, 10)
    starts = [env.reset() for _ in range(3)]
    assert not np.array_equal(starts[0], starts[1])
    assert not np.array_equal(starts[1], starts[2])
    again = SeededEnv("CartPole-v1", 0, 10)
    np.testing.assert_array_equal(np.stack(starts), np.stack([again.reset() for _ in range(3)]))


def test_reseed_every_episode_reproduces_the_seed_bug():
    env = SeededEnv("CartPole-v1", 0, 10, reseed_every_episode=True)
    first = env.reset()
    env.step(0)
    np.testing.assert_array_equal(env.reset(), first)


def test_truncation_at_max_steps_is_not_termination():
    env = SeededEnv("CartPole-v1", 0, 5)
    env.reset()
    flags = [env.step(t % 2)[2:] for t in range(5)]  # alternate: the pole stays up
    assert flags[:4] == [(False, False)] * 4
    assert flags[4] == (False, True)
    env.reset()  # the step counter restarts
    assert env.step(0)[2:] == (False, False)


def test_termination_is_reported_without_truncation():
    env = SeededEnv("CartPole-v1", 0, 500)
    env.reset()
    for t in range(500):
        obs, reward, terminated, truncated = env.step(1)  # always push right: falls
        assert reward == 1.0
        if terminated:
            assert not truncated and t < 100
            break
    assert terminated


def test_no_time_limit_wrapper_below_our_cap():
    """max_steps above gymnasium's own limit is honoured: we unwrap the env."""
    env = SeededEnv("CartPole-v1", 0, 600)
    assert env.max_steps == 600
    assert not hasattr(env._env, "_max_episode_steps")


def test_make_envs_one_per_seed():
    envs = make_envs("Acrobot-v1", [3, 1], 20)
    assert [e.seed for e in envs] == [3, 1]
    assert all(e.max_steps == 20 for e in envs)
    for e in envs:
        e.close()
    assert set(OPTIMAL_RETURN) >= {"CartPole-v1", "Acrobot-v1"}


def test_time_limit_is_the_registered_one():
    assert time_limit("CartPole-v1") == 500 and time_limit("Acrobot-v1") == 500
    assert time_limit("MountainCar-v0") == 200


@pytest.mark.skipif(importlib.util.find_spec("Box2D") is not None, reason="Box2D is installed")
def test_an_env_whose_extra_is_missing_says_what_to_install():
    says = check_env_id("LunarLander-v3")
    assert "needs an optional dependency that is not installed" in says
    assert "gymnasium[box2d]" in says and "\n" not in says


def test_the_envs_facts_match_gymnasium():
    """envfacts knows the study's envs without gymnasium; here it is held against gymnasium."""
    import gymnasium as gym
    import pandas as pd

    from rlstudy import envfacts
    from rlstudy.envs import time_limit

    for env_id, steps in envfacts.TIME_LIMIT.items():
        assert time_limit(env_id) == steps
        assert gym.make(env_id).action_space.n == envfacts.N_ACTIONS[env_id]
    frame = pd.DataFrame({"return": [-500.0, -80.0, 500.0], "terminated": [False, True, False]})
    assert envfacts.successes("Acrobot-v1", frame).tolist() == [False, True, False]
    assert envfacts.successes("CartPole-v1", frame).tolist() == [False, False, True]
    assert envfacts.return_bounds("CartPole-v1") == (0.0, 500.0)
    assert envfacts.return_bounds("Acrobot-v1") == (-500.0, 0.0)
    assert envfacts.return_bounds("MountainCar-v0") is None
