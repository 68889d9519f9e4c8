"""modlearn: learning distributed control for 2D lattice modular robots.

The world and the learners are Rust (the ``modlearn`` workspace); this package
puts them in Python:

- :mod:`modlearn.env` -- PettingZoo environments: :func:`modlearn.env.aec_env`
  and :func:`modlearn.env.parallel_env`;
- :class:`VecEnv` -- many worlds stepped per call, numpy arrays in and out;
- :mod:`modlearn.vector` / :mod:`modlearn.sb3` -- a Gymnasium ``VectorEnv``
  and a Stable-Baselines3 ``VecEnv`` of module slots (one per module, shared
  policy) over ``VecEnv``; ``modlearn.sb3`` is the only module needing SB3/torch;
- :func:`train` -- the Rust learners (``modlearn train``), GIL released,
  returning the same summary as ``summary.json``;
- :func:`run` -- episodes of a controller (``modlearn run``).

Every function takes the config keys of the CLI as keyword arguments: the
world keys ``motion``, ``modules``, ``turns``, ``order``, ``observation``,
``ground``, ``scenario`` (a file path, or the map's text when it contains a
newline) and ``seed``. An unknown key or a wrong type raises TypeError, a bad
value ValueError.
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from . import _config
from ._modlearn import Episode, VecEnvCore
from ._modlearn import gait_table as _gait_table
from ._modlearn import run as _run
from ._modlearn import train as _train

__all__ = ["train", "run", "VecEnv", "Episode", "gait_table", "ACTIONS", "WORLD_KEYS", "LEARN_KEYS", "__version__"]
from ._modlearn import __version__  # noqa: E402  (one version: the Rust crates')

#: The nine actions, by index.
ACTIONS = ("N", "NE", "E", "SE", "S", "SW", "W", "NW", "NOP")
WORLD_KEYS = _config.WORLD_KEYS
LEARN_KEYS = _config.LEARN_KEYS

_TRAIN_KEYS = WORLD_KEYS + LEARN_KEYS


def train(
    algo: str = "gaps",
    *,
    episodes: int = 20_000,
    seed: Optional[int] = None,
    seeds: Union[None, str, Sequence[int]] = None,
    threads: int = 0,
    with_rewards: bool = False,
    with_policy: bool = False,
    **config: Any,
) -> Dict[str, Any]:
    """Trains as ``modlearn train`` and returns its ``summary.json`` as a dict.

    ``algo``: ``gaps``, ``dgaps``, ``igaps`` or ``qlearn``. ``episodes`` per
    seed; one ``seed`` or several ``seeds`` (a list, or ``"1..20"`` as the
    CLI), run in parallel on ``threads`` threads (0 = one per core); the
    results do not depend on the thread count. Other keys: the world keys and
    the learning keys of ``modlearn train`` (``alpha``, ``tau``, ``mask``,
    ``epsilon``, ``gamma``, ``q_alpha``, ``exploration``, ``schedule``,
    ``stage_budget``, ``block``, and the ``best`` preset's ``preset``,
    ``baseline``, ``alpha_decay``, ``tau_start``, ``tau_episodes``,
    ``normalize``, ``share_reward``, ``share_params``, ``baseline_scope``,
    ``baseline_per``, and ``credit``, ``tau_end``, ``tau_end_start``,
    ``tau_end_episodes``; see
    docs/learning.md). ``init`` is where θ starts (``"zero"``,
    ``"hand-fast"``, ``"hand-shape"`` at ``init_strength``, or
    ``"policy:FILE"``, a saved policy file). The GIL is released while
    training; Ctrl-C stops at the next block of episodes and raises
    KeyboardInterrupt.

    A world family (``modlearn train --scenario A --scenario B --modules
    4..25``, docs/families.md): ``scenario`` may be a list of paths or
    map texts, or a folder (its ``*.txt`` files sorted by name); ``modules``
    a range or list as text (``"4..25"``, ``"4,9,16"``) or a list of ints.
    The family is every scenario × every size; each episode's world is drawn
    from it with the run's generator.

    ``with_rewards`` adds each seed's per-episode rewards to its entry of
    ``runs`` (``"rewards"``), ``with_policy`` its learned policy file
    (``"policy"``, as ``policies/seed-N.json``); without them the dict equals
    the CLI's summary.json.
    """
    _config.check_keys(config, _TRAIN_KEYS, "train")
    if seed is not None and seeds is not None:
        raise ValueError("give seed or seeds, not both")
    seed_list = [_config.as_uint("seed", seed)] if seed is not None else (_config.parse_seeds(seeds) if seeds is not None else [1])
    config = dict(config, algo=_config.as_str("algo", algo))
    family = _config.family_of(config)
    preset = config.pop("preset", None)
    text = _train(
        episodes=_config.as_uint("episodes", episodes),
        seeds=seed_list,
        threads=_config.as_uint("threads", threads, 4096),
        with_rewards=_config.optional_bool("with_rewards", with_rewards),
        with_policy=_config.optional_bool("with_policy", with_policy),
        preset=None if preset is None else _config.as_str("preset", preset),
        learn=_config.learn_of(config),
        world=_config.world_of(config),
        scenarios=family.get("scenarios"),
        sizes=_sizes_text(family),
    )
    return json.loads(text)


def _sizes_text(family: Dict[str, Any]) -> Optional[str]:
    """A family's robot sizes as ``--modules`` takes them (``"4..25"``, ``"4,9"``)."""
    if "sizes" in family:
        return ",".join(str(n) for n in family["sizes"])
    return family.get("sizes_text")


def run(
    controller: Union[str, Sequence[int], np.ndarray] = "random",
    *,
    episodes: int = 1000,
    seed: int = 1,
    trace: Union[None, bool, str, "os.PathLike[str]"] = None,
    **config: Any,
) -> Dict[str, Any]:
    """Runs episodes of a controller as ``modlearn run --json``.

    ``controller``: ``"random"``, ``"hand-fast"``, ``"hand-shape"``,
    ``"policy:FILE"`` (a learned policy, sampled), ``"greedy:FILE"`` (argmax),
    or a sequence of actions indexed by observation (a rule table of 256 or
    6561 entries). Returns the CLI's JSON object plus ``"rewards"`` (every
    episode's reward). ``trace``: a path to write the first episode's SPEC
    trace to (as ``--trace``), or ``True`` to return it under ``"trace"``.
    """
    _config.check_keys(config, WORLD_KEYS, "run")
    world = _config.world_of(config)
    kwargs: Dict[str, Any] = {}
    if isinstance(controller, str):
        name = controller
        kwargs = {"controller": controller}
    elif isinstance(controller, (Sequence, np.ndarray)):
        name = "table"
        arr = np.asarray(controller)
        if arr.ndim != 1 or arr.dtype.kind not in "iu":
            raise TypeError("a controller table must be a 1-D sequence of ints (an action per observation)")
        kwargs = {"table": [int(a) for a in arr]}
    else:
        raise TypeError(f"controller must be a name or a table of actions, not {type(controller).__name__}")
    want_trace = trace is not None and trace is not False
    if want_trace and not (trace is True or isinstance(trace, (str, os.PathLike))):
        raise TypeError("trace must be a path or True")
    text, trace_text = _run(
        controller_name=name,
        episodes=_config.as_uint("episodes", episodes),
        seed=_config.as_uint("seed", seed),
        trace=want_trace,
        world=world,
        **kwargs,
    )
    out = json.loads(text)
    if want_trace:
        if trace is True:
            out["trace"] = trace_text
        else:
            with open(os.fspath(trace), "w", encoding="utf-8") as f:
                f.write(trace_text or "")
    return out


def gait_table(name: str = "hand-fast", motion: str = "free", observation: str = "binary") -> List[int]:
    """The hand-designed gait ``name`` (``hand-fast``, ``hand-shape``) as a
    list of actions indexed by observation (``NOP`` where no rule matches)."""
    return list(_gait_table(_config.as_str("name", name), _config.as_str("motion", motion), _config.as_str("observation", observation)))


class VecEnv:
    """Many worlds stepped per call, numpy arrays in and out, GIL released.

    ``mode="aec"`` (default): each :meth:`step` executes one module action in
    every world, the AEC semantics: ``obs, agents = reset()``, then
    ``obs, rewards, dones, agents = step(actions)``, with ``actions`` an int
    array of shape ``(num_envs,)`` for each world's current actor (its id in
    ``agents``). ``mode="parallel"``: each :meth:`step` is one whole turn of
    every world, the Parallel semantics: ``obs = reset()`` of shape
    ``(num_envs, N)``, ``obs, rewards, dones = step(actions)`` with
    ``actions`` of shape ``(num_envs, N)``.

    Observations are int64 indices (``observation_format="digits"``: an extra
    axis of the 8 neighbour codes); rewards float64 (each actor's own x
    change, or with ``reward="global"`` the episode's R on its last action /
    turn); ``dones[i]`` says that world i's episode just ended: it has already
    restarted, and ``obs``/``agents`` are its new episode's.
    World ``i`` is seeded with ``seed + i``, so it equals
    ``aec_env(seed=seed + i)`` under the same actions. With ``threads=True``
    large batches step on all cores (results do not depend on it).
    """

    def __init__(
        self,
        num_envs: int,
        *,
        mode: str = "aec",
        observation_format: str = "index",
        reward: str = "local",
        threads: bool = True,
        seed: int = 1,
        **config: Any,
    ) -> None:
        _config.check_keys(config, WORLD_KEYS, "VecEnv")
        self.mode = _config.choice("mode", mode, ("aec", "parallel"))
        self.observation_format = _config.choice("observation_format", observation_format, ("index", "digits"))
        self.reward = _config.choice("reward", reward, ("local", "global"))
        self._core = VecEnvCore(
            _config.as_uint("num_envs", num_envs),
            seed=_config.as_uint("seed", seed),
            parallel=self.mode == "parallel",
            digits=self.observation_format == "digits",
            global_reward=self.reward == "global",
            threads=_config.optional_bool("threads", threads),
            world=_config.world_of(config),
        )
        self.num_envs = self._core.num_envs
        self.num_modules = self._core.n
        self.turns = self._core.turns
        self.observation_size = self._core.observation_size

    def reset(self) -> Any:
        """Starts every world. AEC: ``(obs, agents)``; parallel: ``obs``."""
        return self._core.reset()

    def step(self, actions: Any) -> Any:
        """AEC: ``(obs, rewards, dones, agents)``; parallel: ``(obs, rewards, dones)``."""
        if type(actions) is not np.ndarray or actions.dtype != np.int64:
            arr = np.asarray(actions)
            if arr.dtype.kind not in "iu":
                raise TypeError(f"actions must be integers 0-8, not an array of {arr.dtype}")
            actions = arr.astype(np.int64)
        if not actions.flags.c_contiguous:
            actions = np.ascontiguousarray(actions)
        if self.mode == "aec":
            return self._core.step(actions)
        return self._core.step_turn(actions)

    def episode_returns(self) -> np.ndarray:
        """Each world's last finished episode's global reward R (NaN before one)."""
        return self._core.episode_returns()

    def episode_counts(self) -> np.ndarray:
        """How many episodes each world has finished."""
        return self._core.episode_counts()

    def positions(self, i: int) -> List[tuple]:
        """The cells of world ``i``'s modules, by id."""
        return self._core.positions(i)

    def render(self, i: int = 0, scale: int = 16) -> np.ndarray:
        """World ``i`` as an (H, W, 3) uint8 image."""
        return self._core.rgb(i, scale)
