"""Tasks and sensors (SPEC v3 section 13) from Python: the world keys `task`,
`sensors` and `goal`, success in the environments' infos and terminations,
and the same records as the CLI."""

import json

import pytest

import modlearn
from modlearn.env import aec_env, parallel_env

REACH = "task = reach\nturns = 80\n..........*\nooo........\nooo........\nooo........\n"


def test_a_reached_goal_terminates_the_aec_episode_and_says_so():
    env = aec_env(scenario=REACH, seed=3)
    table = modlearn.gait_table("hand-fast", "free", "binary")
    env.reset()
    ends = []
    for agent in env.agent_iter():
        obs, _, term, trunc, info = env.last()
        if term or trunc:
            ends.append((term, trunc, info))
        env.step(None if term or trunc else table[int(obs)])
    assert len(ends) == 9
    for term, trunc, info in ends:
        assert term and not trunc
        assert info["task"] == "reach" and info["success"] is True and info["measure"] == 0.0
    assert env.episode.turn < 80


def test_the_parallel_env_terminates_at_success_and_rewards_distances():
    env = parallel_env(scenario=REACH, seed=4)
    obs, _ = env.reset()
    # Every module tries NE, E, SE in turn: the robot walks towards the goal.
    t = 0
    total = {a: 0.0 for a in env.possible_agents}
    while env.agents:
        obs, rewards, terms, truncs, infos = env.step({a: (1, 2, 3)[t % 3] for a in env.agents})
        for a, r in rewards.items():
            total[a] += r
        t += 1
    assert infos["module_0"]["task"] == "reach"
    done = next(iter(terms.values())) or next(iter(truncs.values()))
    assert done
    # A module's local rewards add up to its own distance's fall (d_m(0) - d_m(T)).
    assert all(float(r) == total[a] for a, r in zip(env.possible_agents, env.episode.local_rewards))


def test_run_with_a_task_equals_the_cli(cli, tmp_path):
    course = tmp_path / "reach.txt"
    course.write_text(REACH)
    out = json.loads(cli("run", "--controller", "hand-fast", "--episodes", 40, "--seed", 2, "--json", "--scenario", course))
    got = modlearn.run("hand-fast", episodes=40, seed=2, scenario=str(course))
    for key in out:
        if key != "wall_seconds":
            assert got[key] == out[key], key
    assert out["task"] == "reach" and out["success_rate"] == 1.0
    # The same world from keys: a goal on flat ground.
    flat = modlearn.run("hand-fast", episodes=20, seed=2, task="reach", goal=(12, 0), turns=80)
    assert flat["task"] == "reach" and flat["success_rate"] is not None


def test_sensors_fold_into_the_observation():
    plain = aec_env(seed=1)
    sensed = aec_env(seed=1, sensors=["gradient8"])
    assert sensed.observation_space("module_0").n == 256 * 9
    plain.reset()
    sensed.reset()
    assert int(sensed.observe("module_0")) % 256 == int(plain.observe("module_0"))
    with pytest.raises(ValueError, match="target"):
        aec_env(sensors="target")


def test_training_a_task_reports_its_figures():
    s = modlearn.train(
        "gaps", episodes=300, seed=1, task="reach", goal="6,0", turns=40, sensors="gradient8", modules=4
    )
    run = s["runs"][0]
    assert run["task"] == "reach" and 0.0 <= run["success_rate"] <= 1.0
    assert s["aggregate"]["task"] == "reach"
