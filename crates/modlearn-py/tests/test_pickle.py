"""Pickling and deep copies: an environment restored mid-episode continues
byte for byte as the original, independently of it; SuperSuit's standard
``concat_vec_envs_v1`` works with and without worker processes."""

import copy
import pickle
import re

import numpy as np
import pytest

from modlearn import Episode
from modlearn.env import aec_env, parallel_env

from conftest import OBSTACLES

CONFIGS = [
    pytest.param({}, id="default"),
    pytest.param({"scenario": str(OBSTACLES), "motion": "sliding"}, id="obstacles-sliding"),
    pytest.param({"modules": 5, "order": "per-episode", "observation_format": "digits"}, id="digits"),
]


def aec_steps(env, rng, k):
    """k actions (or the episode's end) of random play; returns what was seen."""
    seen = []
    for _ in range(k):
        if env._over:
            break
        obs, _, _, _, _ = env.last()
        a = int(rng.integers(9))
        env.step(a)
        seen.append((env.agent_selection, np.asarray(obs).tolist(), dict(env.rewards)))
    return seen


def aec_finish(env, rng):
    seen = aec_steps(env, rng, 10**6)
    return seen, env.trace(), env.episode.positions


@pytest.mark.parametrize("config", CONFIGS)
@pytest.mark.parametrize("copier", ["pickle", "deepcopy"])
def test_aec_copy_continues_byte_identically(config, copier):
    env = aec_env(seed=3, record=True, reward="global", **config)
    env.reset()
    aec_steps(env, np.random.default_rng(0), 37)  # mid-turn
    clone = copy.deepcopy(env) if copier == "deepcopy" else pickle.loads(pickle.dumps(env))
    assert clone.episode.positions == env.episode.positions
    assert clone.agent_selection == env.agent_selection
    assert clone.episode.last_event() == env.episode.last_event()
    a = aec_finish(env, np.random.default_rng(1))
    b = aec_finish(clone, np.random.default_rng(1))
    assert a == b and a[1] is not None
    # The next episodes continue one generator in both.
    env.reset()
    clone.reset()
    assert aec_finish(env, np.random.default_rng(2)) == aec_finish(clone, np.random.default_rng(2))


def test_a_copy_is_independent():
    env = aec_env(seed=5, record=True)
    env.reset()
    aec_steps(env, np.random.default_rng(0), 20)
    before = env.episode.positions
    clone = copy.deepcopy(env)
    aec_steps(clone, np.random.default_rng(7), 200)
    assert env.episode.positions == before and env.episode.turn != clone.episode.turn
    assert env.rewards is not clone.rewards


def parallel_play(env, rng, turns):
    out = []
    for _ in range(turns):
        if not env.agents:
            break
        acts = {a: int(rng.integers(9)) for a in env.agents}
        obs, rew, _, trunc, _ = env.step(acts)
        out.append(({a: np.asarray(o).tolist() for a, o in obs.items()}, rew, trunc))
    return out


@pytest.mark.parametrize("config", CONFIGS)
def test_parallel_copy_continues_byte_identically(config):
    env = parallel_env(seed=8, record=True, **config)
    env.reset()
    parallel_play(env, np.random.default_rng(0), 13)
    for clone in (copy.deepcopy(env), pickle.loads(pickle.dumps(env))):
        assert clone.timing == "turn-start"
        a = parallel_play(copy.deepcopy(env), np.random.default_rng(1), 10**6)
        b = parallel_play(clone, np.random.default_rng(1), 10**6)
        assert a == b
        assert clone.trace() is not None
    env2 = copy.deepcopy(env)
    parallel_play(env, np.random.default_rng(3), 10**6)
    parallel_play(env2, np.random.default_rng(3), 10**6)
    assert env.trace() == env2.trace()


def test_fresh_and_finished_environments_pickle():
    env = parallel_env(seed=2, turns=3)
    clone = pickle.loads(pickle.dumps(env))  # never reset
    assert clone.reset()[0] == env.reset()[0]
    parallel_play(env, np.random.default_rng(0), 10)
    assert not env.agents
    done = pickle.loads(pickle.dumps(env))
    assert done.episode.done and done.episode.positions == env.episode.positions
    assert done.reset()[0] == env.reset()[0]


def test_a_bad_state_is_refused():
    with pytest.raises(ValueError, match="not a modlearn episode state"):
        Episode.from_state("{}")
    state = re.sub(r'"version":\d+', '"version":99', Episode(seed=1).state_json())
    with pytest.raises(ValueError, match="version 99"):
        Episode.from_state(state)


ss = pytest.importorskip("supersuit", reason="SuperSuit is not installed (pip install supersuit): recipe not tested")


def supersuit_run(num_cpus, turns=6, steps=14):
    env = ss.pettingzoo_env_to_vec_env_v1(parallel_env(modules=4, turns=turns, reward="global"))
    # Two copies: with num_cpus=2 each worker holds one, and SuperSuit seeds
    # worker w with seed + w, so copy i gets seed + i as without workers (with
    # more copies than workers SuperSuit's seeds overlap; docs/python.md).
    venv = ss.concat_vec_envs_v1(env, 2, num_cpus=num_cpus, base_class="gymnasium")
    try:
        obs, _ = venv.reset(seed=11)
        out = [np.asarray(obs).copy()]
        rng = np.random.default_rng(0)
        for _ in range(steps):
            obs, rew, term, trunc, _ = venv.step(rng.integers(0, 9, size=venv.num_envs))
            out.append((np.asarray(obs).copy(), np.asarray(rew).copy(), np.asarray(trunc).copy()))
        return out
    finally:
        venv.close()


def test_supersuit_concat_vec_envs_with_and_without_processes():
    inline = supersuit_run(0)
    procs = supersuit_run(2)
    assert len(inline) == len(procs)
    for a, b in zip(inline, procs):
        for x, y in zip(a if isinstance(a, tuple) else (a,), b if isinstance(b, tuple) else (b,)):
            np.testing.assert_array_equal(x, y)
    # The rewards arrive: R in the last turn of each episode.
    assert any(np.abs(step[1]).sum() > 0 for step in inline[1:])
