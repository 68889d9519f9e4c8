"""Stable-Baselines3 through the adapter and through SuperSuit's standard
recipe, with `PPO(seed=...)`: runs and is reproducible. Skipped, with the
reason, where SB3 or torch is not installed (CI installs torch only from a
CPU-only wheel)."""

import csv
import importlib.util
import json

import numpy as np
import pytest

from modlearn.env import parallel_env

from conftest import REPO

torch = pytest.importorskip("torch", reason="torch is not installed (no CPU-only wheel here): SB3 tests skipped")
sb3 = pytest.importorskip("stable_baselines3", reason="stable-baselines3 is not installed: SB3 tests skipped")

from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.vec_env import VecMonitor  # noqa: E402

from modlearn.sb3 import DistinctObsPolicy, ModuleVecEnv  # noqa: E402


def params(model):
    return np.concatenate([p.detach().numpy().ravel() for p in model.policy.parameters()])


def ppo(env, seed):
    torch.set_num_threads(1)
    model = PPO("MlpPolicy", env, n_steps=8, batch_size=64, n_epochs=1, seed=seed, device="cpu")
    model.learn(env.num_envs * 8 * 2)
    return model


def test_ppo_through_the_adapter_runs_and_is_reproducible():
    make = lambda: VecMonitor(ModuleVecEnv(4, modules=4, turns=8, observation_format="digits", reward="team"))
    a, b = ppo(make(), 3), ppo(make(), 3)
    np.testing.assert_array_equal(params(a), params(b))
    c = ppo(make(), 4)
    assert not np.array_equal(params(a), params(c))
    assert len(a.ep_info_buffer) > 0  # VecMonitor saw whole episodes


def test_adapter_infos_and_seed():
    env = ModuleVecEnv(2, modules=3, turns=2)
    env.seed(5)
    obs = env.reset()
    again = ModuleVecEnv(2, modules=3, turns=2, seed=5).reset()
    np.testing.assert_array_equal(obs, again)
    env.step_async(np.full(6, 2))
    env.step_wait()
    env.step_async(np.full(6, 2))
    obs, rew, dones, infos = env.step_wait()
    assert dones.all() and infos[0]["TimeLimit.truncated"] is False
    assert "terminal_observation" in infos[5]
    assert env.get_attr("render_mode") == [None] * 6 and env.env_is_wrapped(object) == [False] * 6


def supersuit_env(num_cpus):
    pytest.importorskip("supersuit")
    from modlearn.supersuit import concat_vec_envs

    # The standard recipe through the package's helper: SuperSuit's ConcatVecEnv
    # and ProcConcatVec have no seed(), which PPO(seed=...) calls (test_supersuit.py).
    return concat_vec_envs(parallel_env(modules=4, turns=8, reward="global"), 4, num_cpus=num_cpus,
                           base_class="stable_baselines3")


@pytest.mark.parametrize("num_cpus", [0, 2])
def test_the_supersuit_recipe_with_ppo_seed(num_cpus):
    env = supersuit_env(num_cpus)
    try:
        a = ppo(env, 1)
    finally:
        env.close()
    env = supersuit_env(num_cpus)
    try:
        b = ppo(env, 1)
    finally:
        env.close()
    np.testing.assert_array_equal(params(a), params(b))


def test_the_ppo_example_writes_its_curve(tmp_path):
    spec = importlib.util.spec_from_file_location("ppo_sb3", REPO / "examples" / "ppo_sb3.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    # A folder that does not exist yet (the issue: FileNotFoundError after the whole run).
    out = tmp_path / "ppo" / "curve.csv"
    args = ["--worlds", "4", "--modules", "4", "--turns", "8", "--episodes", "8",
            "--eval-worlds", "4", "--out", str(out), "--quiet"]
    summary = example.main(args)
    rows = list(csv.DictReader(out.open()))
    assert [int(r["episodes"]) for r in rows] == [4, 8]
    assert float(rows[-1]["wall_seconds"]) >= float(rows[-1]["rollout_seconds"]) > 0
    # The default minibatch divides the rollout (4 worlds x 4 modules x 8 turns = 128).
    assert summary["settings"]["batch_size"] == 128
    saved = json.loads((tmp_path / "ppo" / "curve.json").read_text())
    assert saved["final_greedy_reward"] == summary["final_greedy_reward"] == float(rows[-1]["greedy_reward"])
    assert saved["settings"]["timing"] == "turn-start"


@pytest.mark.parametrize("fmt", ["digits", "index"])
def test_distinct_obs_policy_is_mlp_policy(fmt):
    torch.set_num_threads(1)
    env = ModuleVecEnv(32, observation_format=fmt, modules=6)
    a = PPO("MlpPolicy", env, n_steps=4, batch_size=64, seed=1, device="cpu")
    b = PPO(DistinctObsPolicy, env, n_steps=4, batch_size=64, seed=2, device="cpu")
    b.policy.load_state_dict(a.policy.state_dict())
    with torch.no_grad():  # a policy far from uniform
        for p in a.policy.action_net.parameters():
            p.normal_(0, 1.5)
    b.policy.load_state_dict(a.policy.state_dict())
    obs = torch.as_tensor(env.reset())
    acts = torch.randint(0, 9, (obs.shape[0],))
    out_a = a.policy.evaluate_actions(obs, acts)
    out_b = b.policy.evaluate_actions(obs, acts)
    for x, y in zip(out_a, out_b):
        torch.testing.assert_close(x, y, rtol=1e-5, atol=1e-5)
    sum(o.sum() for o in out_a).backward()
    sum(o.sum() for o in out_b).backward()
    for p, q in zip(a.policy.parameters(), b.policy.parameters()):
        torch.testing.assert_close(p.grad, q.grad, rtol=1e-4, atol=1e-3)
    torch.testing.assert_close(a.policy.predict_values(obs), b.policy.predict_values(obs), rtol=1e-5, atol=1e-5)
    # Greedy actions are the argmax; sampled ones follow the probabilities.
    np.testing.assert_array_equal(a.predict(obs.numpy(), deterministic=True)[0], b.predict(obs.numpy(), deterministic=True)[0])
    one = obs[:1].repeat(100_000, *([1] * (obs.dim() - 1)))
    probs = a.policy.get_distribution(obs[:1]).distribution.probs[0].detach().numpy()
    acts, _, logp = b.policy.forward(one)
    freq = np.bincount(acts.numpy().reshape(-1), minlength=9) / len(one)
    assert np.abs(freq - probs).max() < 0.006, (freq, probs)
    np.testing.assert_allclose(logp[:9].detach().numpy(), np.log(probs[acts[:9].numpy()]), rtol=1e-5)


def test_ppo_with_distinct_obs_policy_is_reproducible():
    make = lambda: ModuleVecEnv(4, modules=4, turns=8)
    runs = []
    for _ in range(2):
        torch.set_num_threads(1)
        m = PPO(DistinctObsPolicy, make(), n_steps=8, batch_size=64, n_epochs=2, seed=7, device="cpu")
        m.learn(4 * 4 * 8 * 2)
        runs.append(params(m))
    np.testing.assert_array_equal(*runs)
