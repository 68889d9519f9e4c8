"""Decision timing turn-start (SPEC v2 section 6): the Parallel environment is
the CLI's `--timing turn-start`, byte for byte, and policies trained with it
evaluate in Python as in the CLI."""

import json

import numpy as np
import pytest

import modlearn
from modlearn import Episode
from modlearn.env import aec_env, parallel_env

from conftest import OBSTACLES

WORLDS = [
    pytest.param([], {}, id="default"),
    pytest.param(["--motion", "sliding", "--modules", "6"], {"motion": "sliding", "modules": 6}, id="sliding"),
    pytest.param(["--scenario", OBSTACLES], {"scenario": str(OBSTACLES)}, id="obstacles"),
    pytest.param(["--order", "per-episode", "--turns", "17"], {"order": "per-episode", "turns": 17}, id="per-episode"),
    pytest.param(["--order", "fixed", "--ground", "hidden"], {"order": "fixed", "ground": "hidden"}, id="fixed-hidden"),
]


def parallel_trace(config, seed, table):
    env = parallel_env(seed=seed, record=True, **config)
    obs, _ = env.reset()
    while env.agents:
        obs, *_ = env.step({a: table[int(o)] for a, o in obs.items()})
    return env.trace()


@pytest.mark.parametrize("args, config", WORLDS)
@pytest.mark.parametrize("seed", [1, 42])
def test_parallel_env_is_the_cli_turn_start_trace(cli, tmp_path, args, config, seed):
    path = tmp_path / "trace.jsonl"
    cli("run", "--controller", "hand-fast", "--timing", "turn-start", "--episodes", 1, "--seed", seed, "--trace", path, *args)
    expected = path.read_text()
    assert '"timing":"turn-start"' in expected.splitlines()[0]
    env = parallel_env(seed=seed, **config)
    table = modlearn.gait_table("hand-fast", env.episode.motion, env.episode.observation)
    assert parallel_trace(config, seed, table) == expected
    assert modlearn.run("hand-fast", episodes=1, seed=seed, trace=True, timing="turn-start", **config)["trace"] == expected


@pytest.mark.parametrize("controller", ["random", "hand-fast"])
def test_run_under_turn_start_equals_the_cli(cli, controller):
    out = json.loads(cli("run", "--controller", controller, "--timing", "turn-start", "--episodes", 50, "--seed", 7, "--json"))
    got = modlearn.run(controller, episodes=50, seed=7, timing="turn-start")
    assert out["timing"] == got["timing"] == "turn-start"
    for key in out:
        if key != "wall_seconds":
            assert got[key] == out[key], key


def greedy_actions(theta, obs, masks):
    """argmax θ over the legal actions; ties: NOP if among them, else the lowest index."""
    row = np.where(masks, theta[obs], -np.inf)
    best = np.flatnonzero(row == row.max())
    return 8 if 8 in best else int(best[0])


@pytest.mark.parametrize("mask", ["illegal", "none"])
def test_a_policy_trained_with_turn_start_evaluates_in_python_as_in_the_cli(cli, tmp_path, mask):
    out = tmp_path / "run"
    cli("train", "--preset", "best", "--mask", mask, "--timing", "turn-start", "--modules", "6", "--episodes", "600", "--seed", "3", "--quiet", "--out", out)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["timing"] == "turn-start"
    policy = out / "policy.json"
    p = json.loads(policy.read_text())
    assert p["trained_in"]["timing"] == "turn-start"
    # `modlearn eval` defaults to the policy's timing.
    cli_eval = json.loads(cli("eval", "--policy", policy, "--greedy", "--modules", 6, "--episodes", 30, "--seed", 5, "--json"))
    assert cli_eval["timing"] == "turn-start"
    # So does modlearn.run.
    py_run = modlearn.run(f"greedy:{policy}", modules=6, episodes=30, seed=5)
    assert py_run["timing"] == "turn-start" and py_run["mean_reward"] == cli_eval["mean_reward"]
    # And the Parallel environment driven by the greedy rules gives the same episodes.
    theta = np.array(p["tables"][0]["theta"])
    env = parallel_env(seed=5, modules=6)
    rewards = []
    for k in range(30):
        obs, _ = env.reset(seed=5 if k == 0 else None)
        while env.agents:
            masks = env.action_masks() if mask == "illegal" else {a: np.ones(9, bool) for a in env.agents}
            obs, *_ = env.step({a: greedy_actions(theta, int(o), masks[a]) for a, o in obs.items()})
        rewards.append(env.episode.reward)
    assert rewards == py_run["rewards"]
    assert np.mean(rewards) == pytest.approx(cli_eval["mean_reward"], abs=1e-12)


def test_train_takes_the_timing_and_reports_it(cli, tmp_path):
    out = tmp_path / "run"
    cli("train", "--timing", "turn-start", "--modules", "4", "--episodes", "300", "--seeds", "1,2", "--quiet", "--out", out)
    expected = json.loads((out / "summary.json").read_text())
    got = modlearn.train(seeds=[1, 2], modules=4, episodes=300, timing="turn-start")
    for s in (expected, got):
        for r in s["runs"]:
            r.pop("wall_seconds"), r.pop("actions_per_sec")
    assert got == expected and got["timing"] == "turn-start"
    assert 'timing = "turn-start"' in (out / "config.toml").read_text()
    seq = modlearn.train(seeds=[1, 2], modules=4, episodes=300)
    assert seq["timing"] == "sequential" and seq["runs"][0]["final_mean_reward"] != got["runs"][0]["final_mean_reward"]


def test_each_api_keeps_its_timing():
    with pytest.raises(ValueError, match="use parallel_env for turn-start"):
        aec_env(timing="turn-start")
    with pytest.raises(ValueError, match="use aec_env for sequential"):
        parallel_env(timing="sequential")
    assert aec_env().timing == "sequential" and parallel_env().timing == "turn-start"
    assert parallel_env().episode.timing == "turn-start"
    with pytest.raises(ValueError, match="AEC mode has decision timing sequential"):
        modlearn.VecEnv(2, timing="turn-start")
    assert modlearn.VecEnv(2, mode="parallel")._core.timing == "turn-start"
    ep = Episode(timing="turn-start")
    ep.reset()
    with pytest.raises(RuntimeError, match="step whole turns"):
        ep.step(8)
    with pytest.raises(ValueError, match="decision timing"):
        Episode(timing="later")


def test_masks_are_those_at_the_turn_start():
    # At an episode's start the AEC env's first actor sees the same world as
    # every module of the Parallel env: its legal actions are the mask.
    for seed in range(5):
        p = parallel_env(seed=seed, modules=6)
        p.reset()
        a = aec_env(seed=seed, modules=6)
        a.reset()
        first = a.agent_selection
        assert p.action_masks()[first].tolist() == a.episode.legal_actions()
        assert all(m[8] for m in p.action_masks().values())
        p.step({x: 2 for x in p.agents})
        assert set(p.action_masks()) == set(p.agents)
