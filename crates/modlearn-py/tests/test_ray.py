"""The Ray Tune example on a local one-node Ray, with a tiny budget."""

import importlib.util
import json

import pytest

import modlearn

from conftest import REPO

ray = pytest.importorskip("ray", reason="ray[tune] is not installed (pip install 'ray[tune]'): Ray example not tested")


def load_example():
    spec = importlib.util.spec_from_file_location("ray_tune_sweep", REPO / "examples" / "ray_tune_sweep.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_ray_tune_sweep(tmp_path):
    example = load_example()
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        out = tmp_path / "sweep.json"
        trials = example.main(
            [
                "--alphas", "0.003,0.02",
                "--seeds", "1..2",
                "--episodes", "200",
                "--set", "modules=4",
                "--set", "turns=20",
                "--storage", str(tmp_path / "ray"),
                "--out", str(out),
            ]
        )
    finally:
        ray.shutdown()
    assert [(t["config"]["alpha"], t["config"]["seed"]) for t in trials] == [(0.003, 1), (0.003, 2), (0.02, 1), (0.02, 2)]
    assert json.loads(out.read_text()) == trials
    # Each trial's summary is modlearn.train's for that config.
    for t in trials:
        c = dict(t["config"])
        direct = modlearn.train(**c)
        for run, ref in zip(t["summary"]["runs"], direct["runs"]):
            for key in ("wall_seconds", "actions_per_sec"):
                run.pop(key), ref.pop(key)
        assert t["summary"] == direct
