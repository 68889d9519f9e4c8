"""Bad input raises ValueError/TypeError with a clear message, never a crash."""

import numpy as np
import pytest

import modlearn
from modlearn.env import aec_env, parallel_env


@pytest.mark.parametrize(
    "make",
    [aec_env, parallel_env, lambda **k: modlearn.VecEnv(2, **k), lambda **k: modlearn.train(episodes=10, **k),
     lambda **k: modlearn.run(episodes=1, **k)],
    ids=["aec", "parallel", "vec", "train", "run"],
)
def test_unknown_key(make):
    with pytest.raises(TypeError, match="unknown config key 'modulez'"):
        make(modulez=3)


@pytest.mark.parametrize(
    "config, error, message",
    [
        ({"modules": "9"}, TypeError, "modules must be an int"),
        ({"modules": 2.5}, TypeError, "modules must be an int"),
        ({"modules": True}, TypeError, "modules must be an int"),
        ({"modules": 0}, ValueError, "modules must be at least 1"),
        ({"modules": -3}, ValueError, "modules must be in"),
        ({"turns": 0}, ValueError, "turns must be at least 1"),
        ({"turns": 2**40}, ValueError, "turns must be in"),
        ({"motion": "flying"}, ValueError, "unknown motion model `flying`"),
        ({"motion": 3}, TypeError, "motion must be a str"),
        ({"order": "sorted"}, ValueError, "unknown module order"),
        ({"observation": "quaternary"}, ValueError, "unknown observation mode"),
        ({"ground": "lava"}, ValueError, "unknown ground mode"),
        ({"scenario": "no/such/file.txt"}, ValueError, "no such file"),
        ({"scenario": "ooo\nxyz\n"}, ValueError, "unknown character"),
        ({"scenario": "o.o\no.o\n"}, ValueError, "disconnected"),
        ({"scenario": 5}, TypeError, "scenario must be a path"),
        ({"seed": -1}, ValueError, "seed must be in"),
        ({"seed": "1"}, TypeError, "seed must be an int"),
        ({"reward": "team"}, ValueError, "unknown reward"),
        ({"observation_format": "bits"}, ValueError, "unknown observation_format"),
        ({"render_mode": "human"}, ValueError, "unknown render_mode"),
    ],
)
def test_bad_env_config(config, error, message):
    with pytest.raises(error, match=message):
        aec_env(**config)


@pytest.mark.parametrize("action, error", [(9, ValueError), (-1, ValueError), (1.5, TypeError), ("N", TypeError),
                                           (None, TypeError), (2**70, ValueError)])
def test_bad_action_aec(action, error):
    env = aec_env()
    env.reset()
    with pytest.raises(error):
        env.step(action)
    # The environment is still usable.
    env.step(np.int32(8))


def test_bad_action_messages():
    env = aec_env()
    env.reset()
    with pytest.raises(ValueError, match=r"action 9 is outside 0..=8"):
        env.step(9)
    p = parallel_env(modules=3)
    p.reset()
    with pytest.raises(ValueError, match="action 12 is outside"):
        p.step({"module_0": 12, "module_1": 0, "module_2": 0})
    with pytest.raises(ValueError, match="no action for module_2"):
        p.step({"module_0": 1, "module_1": 0})
    with pytest.raises(ValueError, match="unknown agent 'module_9'"):
        p.step({"module_9": 1})
    with pytest.raises(TypeError, match="must be an int"):
        p.step({"module_0": 1.0, "module_1": 0, "module_2": 0})


def test_bad_vec_actions():
    v = modlearn.VecEnv(3, modules=4)
    v.reset()
    with pytest.raises(ValueError, match=r"actions\[1\] = 9 is outside"):
        v.step(np.array([0, 9, 0]))
    with pytest.raises(ValueError, match="expected 3 actions"):
        v.step(np.array([0, 1]))
    with pytest.raises(TypeError, match="integers"):
        v.step(np.array([0.0, 1.0, 2.0]))
    p = modlearn.VecEnv(2, modules=4, mode="parallel")
    p.reset()
    with pytest.raises(ValueError, match=r"shape \(2, 4\)"):
        p.step(np.zeros((2, 3), dtype=np.int64))
    with pytest.raises(ValueError, match="num_envs must be at least 1"):
        modlearn.VecEnv(0)
    with pytest.raises(ValueError, match="unknown mode"):
        modlearn.VecEnv(1, mode="async")


@pytest.mark.parametrize(
    "kwargs, error, message",
    [
        ({"algo": "ppo"}, ValueError, "unknown algorithm `ppo`"),
        ({"alpha": -1.0}, ValueError, "invalid alpha"),
        ({"alpha": "fast"}, TypeError, "alpha must be a number"),
        ({"mask": "some"}, ValueError, "unknown mask"),
        ({"episodes": 0}, ValueError, "episodes must be at least 1"),
        ({"seeds": "5..1"}, ValueError, "empty seed range"),
        ({"seeds": "a,b"}, ValueError, "not a seed list"),
        ({"seed": 1, "seeds": [2]}, ValueError, "not both"),
        ({"algo": "igaps", "schedule": [3, 2, 9]}, ValueError, "strictly increase"),
        ({"exploration": "greedy", "algo": "qlearn"}, ValueError, "unknown exploration"),
    ],
)
def test_bad_train_config(kwargs, error, message):
    kwargs.setdefault("episodes", 10)
    with pytest.raises(error, match=message):
        modlearn.train(**kwargs)


def test_bad_run_controller(tmp_path):
    with pytest.raises(ValueError, match="unknown controller `fast`"):
        modlearn.run("fast")
    with pytest.raises(ValueError, match="cannot read policy"):
        modlearn.run("policy:" + str(tmp_path / "missing.json"))
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    with pytest.raises(ValueError, match="not a modlearn policy file"):
        modlearn.run("greedy:" + str(bad))
    with pytest.raises(ValueError, match="one action per observation"):
        modlearn.run([0, 1, 2])
    with pytest.raises(ValueError, match="outside 0..=8"):
        modlearn.run([9] * 256)
