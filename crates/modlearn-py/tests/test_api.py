"""PettingZoo's own conformance tests on both environments."""

import warnings

import pytest
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test, seed_test

from modlearn.env import aec_env, parallel_env

from conftest import OBSTACLES

CONFIGS = [
    pytest.param({}, id="free"),
    pytest.param({"motion": "sliding"}, id="sliding"),
    pytest.param({"scenario": str(OBSTACLES)}, id="obstacles-free"),
    pytest.param({"scenario": str(OBSTACLES), "motion": "sliding"}, id="obstacles-sliding"),
    pytest.param({"modules": 5, "turns": 7, "order": "fixed", "reward": "global"}, id="global-fixed"),
    pytest.param({"observation_format": "digits", "order": "per-episode", "ground": "hidden"}, id="digits"),
]


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        # Discrete observations are numpy scalars, not arrays: api_test warns about that.
        warnings.simplefilter("ignore", UserWarning)
        yield


@pytest.mark.parametrize("config", CONFIGS)
def test_aec_api(config):
    api_test(aec_env(**config), num_cycles=300)


@pytest.mark.parametrize("config", CONFIGS)
def test_parallel_api(config):
    parallel_api_test(parallel_env(**config), num_cycles=300)


@pytest.mark.parametrize("config", CONFIGS)
def test_seed(config):
    seed_test(lambda: aec_env(**config), num_cycles=100)
    parallel_seed_test(lambda: parallel_env(**config), num_cycles=100)


def test_render_modes():
    env = aec_env(render_mode="ansi", scenario=str(OBSTACLES))
    env.reset(seed=1)
    picture = env.render()
    assert picture.count("o") == 9 and "#" in picture and picture.rstrip().endswith("=")
    env = aec_env(render_mode="rgb_array", render_scale=4)
    env.reset(seed=1)
    img = env.render()
    assert img.dtype.name == "uint8" and img.ndim == 3 and img.shape[2] == 3
    lines = aec_env(render_mode="ansi")
    lines.reset(seed=1)
    rows = len(lines.render().splitlines())
    assert img.shape[0] == rows * 4
    assert aec_env().render() is None
