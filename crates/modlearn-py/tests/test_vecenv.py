"""VecEnv: world i equals aec_env(seed=seed+i) / parallel_env under the same actions."""

import numpy as np

import modlearn
from modlearn.env import aec_env, parallel_env

from conftest import OBSTACLES


def test_aec_mode_equals_the_aec_env():
    b, turns, n = 300, 6, 5  # 300 worlds: the multi-threaded path
    v = modlearn.VecEnv(b, seed=10, modules=n, turns=turns)
    obs, agents = v.reset()
    envs = [aec_env(seed=10 + i, modules=n, turns=turns) for i in range(0, b, 37)]
    for e in envs:
        e.reset()
    rng = np.random.default_rng(1)
    for step in range(n * turns * 2 + 3):  # over two episodes (auto-reset)
        for k, e in enumerate(envs):
            i = 37 * k
            if e._over:
                assert dones_prev[i]
                e.reset()
            assert e.agent_selection == f"module_{agents[i]}"
            assert int(e.last()[0]) == obs[i]
        acts = rng.integers(0, 9, size=b)
        obs, rewards, dones, agents = v.step(acts)
        dones_prev = dones
        for k, e in enumerate(envs):
            i = 37 * k
            actor = e.agent_selection
            e.step(int(acts[i]))
            assert e.rewards[actor] == rewards[i]
            assert e._over == bool(dones[i])
    assert (v.episode_counts() == 2).all()


def test_parallel_mode_equals_the_parallel_env():
    b, turns = 4, 5
    v = modlearn.VecEnv(b, mode="parallel", seed=3, scenario=str(OBSTACLES), turns=turns, reward="global")
    envs = [parallel_env(seed=3 + i, scenario=str(OBSTACLES), turns=turns, reward="global") for i in range(b)]
    obs = v.reset()
    n = v.num_modules
    outs = [e.reset()[0] for e in envs]
    rng = np.random.default_rng(2)
    for t in range(turns):
        for i in range(b):
            assert [int(outs[i][f"module_{m}"]) for m in range(n)] == list(obs[i])
        acts = rng.integers(0, 9, size=(b, n))
        obs, rewards, dones = v.step(acts)
        for i, e in enumerate(envs):
            o, r, _, trunc, _ = e.step({f"module_{m}": int(acts[i, m]) for m in range(n)})
            assert [r[f"module_{m}"] for m in range(n)] == list(rewards[i])
            assert dones[i] == trunc["module_0"]
            if t < turns - 1:
                outs[i] = o
    assert dones.all()
    assert np.allclose(v.episode_returns(), [e.episode.reward for e in envs])


def test_digits_format_and_shapes():
    v = modlearn.VecEnv(8, observation_format="digits")
    obs, agents = v.reset()
    assert obs.shape == (8, 8) and agents.shape == (8,)
    obs, r, d, a = v.step(np.full(8, 2))
    assert obs.shape == (8, 8) and r.dtype == np.float64 and d.dtype == np.bool_
    p = modlearn.VecEnv(3, mode="parallel", observation_format="digits", modules=4)
    assert p.reset().shape == (3, 4, 8)
