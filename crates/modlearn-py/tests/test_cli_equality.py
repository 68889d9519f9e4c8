"""The Python package against the `modlearn` CLI binary: same traces, same summaries."""

import json

import pytest

import modlearn
from modlearn.env import aec_env

from conftest import FAMILY, OBSTACLES

WORLDS = [
    pytest.param([], {}, id="default"),
    pytest.param(["--motion", "sliding", "--modules", "6"], {"motion": "sliding", "modules": 6}, id="sliding"),
    pytest.param(["--scenario", OBSTACLES], {"scenario": str(OBSTACLES)}, id="obstacles"),
    pytest.param(
        ["--order", "per-episode", "--ground", "hidden", "--turns", "17"],
        {"order": "per-episode", "ground": "hidden", "turns": 17},
        id="per-episode-hidden",
    ),
    pytest.param(["--order", "fixed", "--observation", "ternary"], {"order": "fixed", "observation": "ternary"}, id="fixed-ternary"),
]


def aec_trace(config, seed, episode, actions):
    """The AEC env's trace of its `episode`-th episode after seeding with `seed`,
    the actions replayed in order from `actions` (a fixed sequence)."""
    env = aec_env(record=True, seed=seed, **config)
    env.reset()
    for _ in range(episode):
        while not env._over:
            env.step(8)
        env.reset()
    it = iter(actions)
    for agent in env.agent_iter():
        _, _, term, trunc, _ = env.last()
        env.step(None if term or trunc else next(it))
    return env.trace()


@pytest.mark.parametrize("args, config", WORLDS)
@pytest.mark.parametrize("seed", [1, 42])
def test_aec_episode_equals_the_cli_trace(cli, tmp_path, args, config, seed):
    # hand-fast is a deterministic rule table: it draws nothing from the
    # generator, so the CLI's episode is a fixed action sequence.
    path = tmp_path / "trace.jsonl"
    cli("run", "--controller", "hand-fast", "--episodes", 1, "--seed", seed, "--trace", path, *args)
    expected = path.read_text()
    actions = [json.loads(line)["action"] for line in expected.splitlines()[1:-1]]
    got = aec_trace(config, seed, 0, actions)
    assert got == expected
    # Closed loop: the same gait driven from Python through last()/step().
    env = aec_env(record=True, seed=seed, **config)
    table = modlearn.gait_table("hand-fast", env.episode.motion, env.episode.observation)
    env.reset()
    for agent in env.agent_iter():
        obs, _, _, trunc, _ = env.last()
        env.step(None if trunc else table[int(obs)])
    assert env.trace() == expected
    # And modlearn.run's own trace.
    assert modlearn.run("hand-fast", episodes=1, seed=seed, trace=True, **config)["trace"] == expected


@pytest.mark.parametrize("controller", ["random", "hand-fast", "hand-shape"])
@pytest.mark.parametrize("args, config", WORLDS[:3])
def test_run_equals_the_cli(cli, controller, args, config):
    out = json.loads(cli("run", "--controller", controller, "--episodes", 50, "--seed", 7, "--json", *args))
    got = modlearn.run(controller, episodes=50, seed=7, **config)
    for key in out:
        if key != "wall_seconds":
            assert got[key] == out[key], key


TRAINS = [
    pytest.param(["--modules", "4", "--episodes", "400"], {"modules": 4, "episodes": 400}, id="gaps"),
    pytest.param(
        ["--algo", "dgaps", "--modules", "4", "--episodes", "300", "--mask", "illegal", "--alpha", "0.01"],
        {"algo": "dgaps", "modules": 4, "episodes": 300, "mask": "illegal", "alpha": 0.01},
        id="dgaps-masked",
    ),
    pytest.param(
        ["--algo", "igaps", "--modules", "4", "--episodes", "3000", "--stage-budget", "600", "--block", "20", "--turns", "20"],
        {"algo": "igaps", "modules": 4, "episodes": 3000, "stage_budget": 600, "block": 20, "turns": 20},
        id="igaps",
    ),
    pytest.param(
        ["--algo", "qlearn", "--modules", "4", "--episodes", "300", "--exploration", "boltzmann", "--gamma", "0.8"],
        {"algo": "qlearn", "modules": 4, "episodes": 300, "exploration": "boltzmann", "gamma": 0.8},
        id="qlearn",
    ),
    pytest.param(
        ["--algo", "gaps", "--preset", "best", "--modules", "4", "--episodes", "400", "--tau-episodes", "200"],
        {"algo": "gaps", "preset": "best", "modules": 4, "episodes": 400, "tau_episodes": 200},
        id="gaps-best",
    ),
    pytest.param(
        ["--algo", "dgaps", "--preset", "best", "--modules", "4", "--episodes", "300"],
        {"algo": "dgaps", "preset": "best", "modules": 4, "episodes": 300},
        id="dgaps-best",
    ),
    pytest.param(
        ["--scenario", OBSTACLES, "--episodes", "300", "--motion", "sliding"],
        {"scenario": str(OBSTACLES), "episodes": 300, "motion": "sliding"},
        id="scenario",
    ),
    pytest.param(
        ["--scenario", FAMILY, "--modules", "3..4", "--turns", "20", "--episodes", "300", "--preset", "best"],
        {"scenario": str(FAMILY), "modules": "3..4", "turns": 20, "episodes": 300, "preset": "best"},
        id="family-folder-range",
    ),
    pytest.param(
        ["--scenario", FAMILY / "a-steps.txt", "--scenario", OBSTACLES, "--modules", "4,6", "--algo", "dgaps",
         "--preset", "best", "--turns", "20", "--episodes", "200"],
        {"scenario": [str(FAMILY / "a-steps.txt"), str(OBSTACLES)], "modules": [4, 6], "algo": "dgaps",
         "preset": "best", "turns": 20, "episodes": 200},
        id="family-list-dgaps",
    ),
    pytest.param(
        ["--modules", "3,5", "--episodes", "300", "--preset", "best", "--baseline-scope", "run"],
        {"modules": "3,5", "episodes": 300, "preset": "best", "baseline_scope": "run"},
        id="family-sizes-run-baseline",
    ),
    pytest.param(
        ["--modules", "4", "--episodes", "300", "--preset", "best", "--baseline-per", "observation-offset"],
        {"modules": 4, "episodes": 300, "preset": "best", "baseline_per": "observation-offset"},
        id="baseline-per-observation",
    ),
]


def strip_timing(summary):
    s = json.loads(json.dumps(summary))
    for run in s["runs"]:
        run.pop("wall_seconds")
        run.pop("actions_per_sec")
    return s


@pytest.mark.parametrize("args, config", TRAINS)
def test_train_equals_the_cli_summary(cli, tmp_path, args, config):
    out = tmp_path / "run"
    cli("train", "--seeds", "1,2,3", "--quiet", "--out", out, *args)
    expected = json.loads((out / "summary.json").read_text())
    got = modlearn.train(seeds=[1, 2, 3], **config)
    assert strip_timing(got) == strip_timing(expected)
    # The thread count changes nothing.
    assert strip_timing(modlearn.train(seeds="1..3", threads=1, **config)) == strip_timing(expected)


def test_train_one_seed_equals_the_cli_summary(cli, tmp_path):
    # One seed: the aggregate's standard deviations are missing (null) in both.
    out = tmp_path / "run"
    cli("train", "--seed", "9", "--modules", "4", "--episodes", "300", "--quiet", "--out", out)
    expected = json.loads((out / "summary.json").read_text())
    got = modlearn.train(seed=9, modules=4, episodes=300)
    assert strip_timing(got) == strip_timing(expected)
    assert got["aggregate"]["final_std_reward"] is None


def test_train_policy_runs_back(tmp_path):
    s = modlearn.train(modules=4, episodes=200, seed=5, with_policy=True, with_rewards=True)
    run = s["runs"][0]
    assert len(run["rewards"]) == 200
    path = tmp_path / "policy.json"
    path.write_text(json.dumps(run["policy"]))
    out = modlearn.run(f"greedy:{path}", modules=4, episodes=5)
    assert len(out["rewards"]) == 5


def test_a_family_summary_lists_its_worlds():
    s = modlearn.train(scenario=str(FAMILY), modules=[3, 4], turns=20, episodes=100, seed=2)
    assert [(w["scenario"].rsplit("/", 1)[-1], w["modules"]) for w in s["family"]] == [
        ("a-steps.txt", 3), ("a-steps.txt", 4), ("b-flat.txt", 3), ("b-flat.txt", 4),
    ]
    assert s["modules"] == 4
    # One int size and one file are one world: no family.
    assert "family" not in modlearn.train(scenario=str(FAMILY / "b-flat.txt"), modules=4, episodes=50)
    with pytest.raises(ValueError, match="IGAPS"):
        modlearn.train("igaps", modules="3..4", episodes=10)
    with pytest.raises(ValueError, match="empty range"):
        modlearn.train(modules="5..3", episodes=10)


def test_every_train_flag_is_a_keyword_argument(cli):
    """The keyword arguments of modlearn.train are the flags of modlearn train
    (both come from the options' one declaration): no flag without its keyword."""
    import re

    from modlearn import _config

    flags = set(re.findall(r"^\s+(?:-\w, )?--([a-z][a-z0-9-]*)", cli("train", "--help"), flags=re.M))
    # Flags of the command line's own business (files, folders, sharding, the bar), or spelled
    # differently in Python (seed/seeds are parameters of train itself).
    cli_only = {"config", "out", "resume", "shard", "quiet", "checkpoint-every", "max-memory", "help", "version",
                "seed", "seeds", "threads", "episodes"}
    keywords = set(_config.LEARN_KEYS) | set(_config.WORLD_KEYS)
    missing = {f for f in flags - cli_only if f.replace("-", "_") not in keywords}
    assert not missing, f"flags of `modlearn train` without a keyword argument: {sorted(missing)}"
    extra = {k for k in keywords if k.replace("_", "-") not in flags}
    assert not extra, f"keyword arguments without a flag: {sorted(extra)}"
    # Every option's docs reach Python too.
    assert all(doc for _, _, _, _, doc, _ in _config.LEARN_OPTIONS)
