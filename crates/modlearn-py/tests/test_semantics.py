"""SPEC section 6/7 semantics of the environments."""

import random

import numpy as np
import pytest

import modlearn
from modlearn.env import aec_env, parallel_env

from conftest import OBSTACLES


def play(env, pick, seed=None):
    env.reset(seed=seed)
    seen = []
    for agent in env.agent_iter():
        obs, reward, term, trunc, info = env.last()
        if term or trunc:
            env.step(None)
            continue
        a = pick(agent, obs)
        seen.append((agent, int(obs), a))
        env.step(a)
    return seen


def test_each_turn_every_module_acts_once_in_the_turn_order():
    env = aec_env(modules=6, turns=5, seed=4)
    env.reset()
    for turn in range(5):
        order = [f"module_{i}" for i in env.episode.order]
        acted = []
        for _ in range(6):
            acted.append(env.agent_selection)
            env.step(random.randrange(9))
        assert acted == order, turn
        assert sorted(acted) == sorted(env.possible_agents)
    assert all(env.truncations.values()) and not any(env.terminations.values())


def test_last_observes_just_before_acting():
    env = aec_env(seed=2)
    env.reset()
    for _ in range(200):
        agent = env.agent_selection
        obs, *_ = env.last()
        assert obs == env.episode.observe(int(agent.split("_")[1]))
        env.step(2)
        ev = env.episode.last_event()
        assert ev[2] == obs and ev[1] == int(agent.split("_")[1])


def test_local_rewards_add_up_to_each_modules_x_change():
    env = aec_env(modules=9, turns=30, seed=7)
    env.reset()
    total = {a: 0.0 for a in env.possible_agents}
    for agent in env.agent_iter():
        obs, r, term, trunc, _ = env.last()
        total[agent] += r
        env.step(None if trunc else random.choice([1, 2, 3, 8]))
    local = env.episode.local_rewards
    assert [total[a] for a in env.possible_agents] == [float(x) for x in local]
    assert abs(sum(local) / 9 - env.episode.reward) < 1e-12


def test_global_reward_at_the_end_only():
    env = aec_env(modules=4, turns=10, reward="global", seed=3)
    env.reset()
    rewards = []
    for agent in env.agent_iter():
        obs, r, term, trunc, _ = env.last()
        rewards.append(r)
        env.step(None if trunc else 2)
    big_r = env.episode.reward
    assert all(r == 0.0 for r in rewards[:-4]) and rewards[-4:] == [big_r] * 4


def test_digits_encode_the_index():
    a = aec_env(seed=5, scenario=str(OBSTACLES))
    b = aec_env(seed=5, scenario=str(OBSTACLES), observation_format="digits")
    assert a.episode.observation == "ternary"
    a.reset()
    b.reset()
    for _ in range(100):
        oa, ob = a.last()[0], b.last()[0]
        assert ob.shape == (8,) and int(oa) == sum(int(d) * 3**i for i, d in enumerate(ob))
        act = random.randrange(9)
        a.step(act)
        b.step(act)


def test_parallel_chooses_from_the_turn_start():
    env = parallel_env(modules=6, turns=4, seed=9)
    obs, _ = env.reset()
    ep = env.episode
    while env.agents:
        start = ep.observe_all()
        assert [int(obs[a]) for a in env.possible_agents] == start
        order = ep.order
        acts = {a: random.randrange(9) for a in env.agents}
        obs, rew, term, trunc, info = env.step(acts)
    assert all(trunc.values())
    # The turn structure is the same Stepper as AEC; the moves executed in `order`.
    assert len(order) == 6


def test_parallel_equals_aec_when_observations_are_ignored():
    """With actions that do not depend on observations both APIs run the same episode."""
    rng = np.random.default_rng(0)
    acts = rng.integers(0, 9, size=(20, 5))
    p = parallel_env(modules=5, turns=20, seed=11)
    p.reset()
    a = aec_env(modules=5, turns=20, seed=11)
    a.reset()
    for t in range(20):
        p.step({f"module_{m}": int(acts[t, m]) for m in range(5)})
        for _ in range(5):
            m = int(a.agent_selection.split("_")[1])
            a.step(int(acts[t, m]))
        assert p.episode.positions == a.episode.positions


def test_reset_without_seed_continues_the_generator():
    env = aec_env(seed=1, record=True)
    play(env, lambda *_: 8, seed=1)
    first = env.trace()
    play(env, lambda *_: 8)
    second = env.trace()
    play(env, lambda *_: 8, seed=1)
    assert env.trace() == first and second != first


def test_run_and_gait_tables():
    table = modlearn.gait_table("hand-fast")
    assert len(table) == 256 and all(0 <= a <= 8 for a in table)
    by_name = modlearn.run("hand-fast", episodes=20, seed=3)
    by_table = modlearn.run(table, episodes=20, seed=3)
    assert by_name["rewards"] == by_table["rewards"]
    assert by_name["percent_of_t"] > 50
    out = modlearn.run("random", episodes=3, trace=True)
    assert out["trace"].startswith('{"trace":"modlearn-episode"')
