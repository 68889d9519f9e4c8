"""Limits, not crashes: sizes past the simulator's caps or the memory limit
raise ValueError with the number and the limit (docs/limits.md), a diverging
learner raises ValueError naming the seed, the episode and the step size, and
one-sample statistics are None, never NaN. The interpreter never crashes."""

import math

import pytest

import modlearn
from modlearn.env import aec_env, parallel_env


@pytest.mark.parametrize(
    "make",
    [aec_env, parallel_env, lambda **k: modlearn.VecEnv(2, **k), lambda **k: modlearn.train(episodes=10, **k),
     lambda **k: modlearn.run(episodes=1, **k)],
    ids=["aec", "parallel", "vec", "train", "run"],
)
def test_the_caps_are_value_errors(make):
    with pytest.raises(ValueError, match="1000000000 modules is more than the simulator's limit of 16777216"):
        make(modules=1_000_000_000)
    with pytest.raises(ValueError, match="4000000000 turns is more than the simulator's limit of 67108864"):
        make(turns=4_000_000_000)
    with pytest.raises(ValueError, match="start must be a whole number"):
        make(scenario="modules = 4\nstart = 2147483647\n....\n")


def test_memory_estimates_are_value_errors(monkeypatch):
    with pytest.raises(ValueError, match=r"DGAPS's one table per module: 1000000 tables of 256 rows.*MODLEARN_MAX_MEMORY"):
        modlearn.train("dgaps", modules=1_000_000, episodes=10)
    with pytest.raises(ValueError, match="TiB"):
        modlearn.run(modules=100_000, turns=1_000_000, episodes=1)
    with pytest.raises(ValueError, match="episodes' rewards"):
        modlearn.run(episodes=10**15)
    monkeypatch.setenv("MODLEARN_MAX_MEMORY", "1M")
    with pytest.raises(ValueError, match=r"num_envs = 100000.*1.0 MiB \(MODLEARN_MAX_MEMORY\)"):
        modlearn.VecEnv(100_000)
    monkeypatch.setenv("MODLEARN_MAX_MEMORY", "64K")
    with pytest.raises(ValueError, match="MODLEARN_MAX_MEMORY"):
        modlearn.train(episodes=10)
    monkeypatch.setenv("MODLEARN_MAX_MEMORY", "1G")
    env = aec_env(modules=4)
    env.reset()
    vec = modlearn.VecEnv(1, modules=4)
    monkeypatch.setenv("MODLEARN_MAX_MEMORY", "10K")
    with pytest.raises(ValueError, match="pixels of the picture"):
        env.unwrapped._core.rgb(256)
    with pytest.raises(ValueError, match="pixels of the picture"):
        vec._core.rgb(0, 256)


def test_seed_and_thread_limits():
    with pytest.raises(ValueError, match="seeds is more than the limit"):
        modlearn.train(episodes=10, seeds="1..100000000000")
    with pytest.raises(ValueError, match="worker threads"):
        modlearn.train(episodes=10, threads=2000)


def test_a_diverging_learner_raises_value_error():
    with pytest.raises(ValueError, match=r"seed 4 diverged at episode \d+: θ .* alpha = 1e308"):
        modlearn.train(alpha=1e308, episodes=200, seed=4)


def test_one_episode_has_no_spread():
    r = modlearn.run(episodes=1)
    assert r["std_reward"] is None and r["std_percent_of_t"] is None
    assert math.isfinite(r["mean_reward"])
    s = modlearn.train(episodes=100)
    assert s["aggregate"]["final_std_reward"] is None
