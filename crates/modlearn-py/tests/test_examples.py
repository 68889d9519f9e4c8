"""The examples' own logic, without SB3 or torch: examples/ppo_sb3.py makes
its output folder, checks it before training and never loses a finished run
over the output path; its default minibatch divides the rollout (SB3 warns
about a truncated minibatch otherwise). Their training is tested in
test_sb3.py and test_ray.py."""

import importlib.util
import os

import pytest

from conftest import REPO


def example(name):
    spec = importlib.util.spec_from_file_location(name, REPO / "examples" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def ppo():
    return example("ppo_sb3")


def test_the_default_minibatch_divides_the_rollout(ppo):
    a = ppo.parse([])
    assert a.batch_size is None  # resolved once the rollout is known
    rollout = (a.n_steps or a.turns) * a.worlds * a.modules
    assert rollout == 115_200
    batch = ppo.default_batch_size(rollout)
    assert batch == 1920 and rollout % batch == 0
    for worlds, modules, turns in [(4, 4, 8), (1024, 9, 50), (7, 5, 13)]:
        r = worlds * modules * turns
        assert r % ppo.default_batch_size(r) == 0


def test_a_missing_output_folder_is_made_before_training(ppo, tmp_path):
    out = tmp_path / "ppo" / "seed-1.csv"
    ppo.prepare_output(str(out))
    assert out.parent.is_dir() and not out.exists() and not (out.parent / "seed-1.csv.tmp").exists()


def test_an_unwritable_output_fails_before_training(ppo, tmp_path):
    (tmp_path / "file").write_text("")
    with pytest.raises(SystemExit, match="cannot write the curve to"):
        ppo.prepare_output(str(tmp_path / "file" / "seed-1.csv"))


def test_a_finished_run_is_not_lost_over_its_output_path(ppo, tmp_path, monkeypatch, capsys):
    # The folder vanished during the run: made again.
    out = tmp_path / "gone" / "c.csv"
    assert ppo.write_atomic(str(out), lambda f: f.write("a,b\n")) == str(out)
    assert out.read_text() == "a,b\n"
    # The path cannot be written at all: the file goes to the temporary folder, and the path is said.
    spare = tmp_path / "spare"
    spare.mkdir()
    monkeypatch.setattr(ppo.tempfile, "gettempdir", lambda: str(spare))
    (tmp_path / "file").write_text("")
    bad = tmp_path / "file" / "c.csv"
    written = ppo.write_atomic(str(bad), lambda f: f.write("a,b\n"))
    assert written == os.path.join(str(spare), "c.csv")
    assert (spare / "c.csv").read_text() == "a,b\n"
    assert f"wrote {written} instead of {bad}" in capsys.readouterr().err
