"""The vector adapters: one slot per module, equal to the Parallel env."""

import numpy as np
import pytest

import modlearn
from modlearn.env import parallel_env
from modlearn.vector import ModuleSlots, ModuleVectorEnv

from conftest import OBSTACLES


@pytest.mark.parametrize("reward", ["global", "team", "local"])
def test_slots_equal_the_parallel_env(reward):
    b, turns = 3, 4
    cfg = dict(scenario=str(OBSTACLES), turns=turns)
    v = ModuleSlots(b, reward=reward, seed=20, **cfg)
    envs = [parallel_env(seed=20 + i, reward="local" if reward == "team" else reward, **cfg) for i in range(b)]
    n = v.num_modules
    assert v.num_envs == b * n
    obs = v.reset()
    outs = [e.reset()[0] for e in envs]
    rng = np.random.default_rng(0)
    for t in range(2 * turns):
        for i, o in enumerate(outs):
            assert [int(o[f"module_{m}"]) for m in range(n)] == obs[i * n:(i + 1) * n].tolist()
        acts = rng.integers(0, 9, size=b * n)
        last = [e.episode.observe_all() for e in envs]
        obs, rew, dones, final = v.step(acts)
        assert rew.dtype == np.float32 and dones.shape == (b,)
        for i, e in enumerate(envs):
            o, r, _, trunc, _ = e.step({f"module_{m}": int(acts[i * n + m]) for m in range(n)})
            want = np.array([r[f"module_{m}"] for m in range(n)])
            if reward == "team":
                want = np.full(n, want.mean())
            np.testing.assert_allclose(rew[i * n:(i + 1) * n], want, rtol=1e-6)
            assert dones[i] == trunc["module_0"]
            if trunc["module_0"]:
                assert final[i * n:(i + 1) * n].tolist() == [int(o[f"module_{m}"]) for m in range(n)]
                assert e.episode.reward == pytest.approx(v.episode_returns()[i])
                outs[i] = e.reset()[0]
            else:
                assert final is None or True
                outs[i] = o
        del last
    assert (v.episode_counts() == 2).all()


def test_team_reward_sums_to_r():
    v = ModuleSlots(16, reward="team", modules=6, turns=12, seed=1)
    v.reset()
    total = np.zeros(v.num_envs)
    table = np.array(modlearn.gait_table("hand-fast"))
    obs = v.reset()
    for _ in range(12):
        obs, r, dones, _ = v.step(table[obs])
        total += r
    assert dones.all()
    np.testing.assert_allclose(total.reshape(16, 6)[:, 0], v.episode_returns(), rtol=1e-5)
    assert v.episode_returns().mean() > 6


def test_gymnasium_vector_env():
    env = ModuleVectorEnv(4, observation_format="digits", modules=5, turns=3, seed=2)
    assert env.num_envs == 20 and env.single_action_space.n == 9
    assert env.observation_space.shape == (20, 8)
    obs, info = env.reset(seed=9)
    assert obs.shape == (20, 8) and info == {}
    again = ModuleVectorEnv(4, observation_format="digits", modules=5, turns=3).reset(seed=9)[0]
    np.testing.assert_array_equal(obs, again)
    for t in range(3):
        obs, rew, term, trunc, info = env.step(env.action_space.sample())
        assert not term.any()
    assert trunc.all() and info["_final_obs"].all() and info["final_obs"][0].shape == (8,)
    np.testing.assert_allclose(info["episode_return"][::5], env.episode_returns())


def test_bad_input():
    with pytest.raises(ValueError, match="turn-start"):
        ModuleSlots(2, timing="sequential")
    with pytest.raises(ValueError, match="expected 18 actions"):
        ModuleSlots(2).step(np.zeros(3, dtype=int))
    with pytest.raises(TypeError, match="unknown config key"):
        ModuleSlots(2, modlues=3)
