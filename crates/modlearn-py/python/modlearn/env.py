"""PettingZoo environments of the modlearn world (SPEC v2, sections 3-7).

- :func:`aec_env` -- the AEC (turn-taking) API, which is the world's own
  semantics: one module acts at a time, observing just before it acts.
- :func:`parallel_env` -- the Parallel API: every module chooses at once from
  the observation at the start of the turn; the moves then execute in the
  turn's order.

The world, the turn order and the random number generator live in Rust
(:class:`modlearn._modlearn.Episode`); these classes only keep PettingZoo's
dictionaries.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional

import gymnasium
import numpy as np
from gymnasium.spaces import Discrete, MultiDiscrete
from pettingzoo import AECEnv, ParallelEnv

from . import _config
from ._modlearn import Episode

__all__ = ["aec_env", "parallel_env", "ModlearnAECEnv", "ModlearnParallelEnv", "ENV_KEYS"]

#: Keys accepted by the environments besides the world keys and ``seed``.
ENV_KEYS = ("render_mode", "observation_format", "reward", "record", "render_scale")

_KNOWN = _config.WORLD_KEYS + ("seed",) + ENV_KEYS
_METADATA = {"render_modes": ["ansi", "rgb_array"], "name": "modlearn_v0", "is_parallelizable": True, "render_fps": 10}


class _Common:
    """What both environments share: the Rust episode, agents and spaces."""

    #: The decision timing of this API (SPEC v2 section 6).
    _timing = "sequential"

    def _task_info(self) -> Dict[str, Any]:
        return _info_of(self._core)

    def _setup(self, what: str, config: Dict[str, Any]) -> None:
        _config.check_keys(config, _KNOWN, what)
        config = dict(config)
        timing = config.pop("timing", self._timing)
        if _config.as_str("timing", timing) != self._timing:
            raise ValueError(
                f"{what} has decision timing {self._timing!r}, not {timing!r}: "
                + ("use parallel_env for turn-start (all modules choose at the turn's start)"
                   if self._timing == "sequential"
                   else "use aec_env for sequential (each module observes just before it acts)")
            )
        config["timing"] = self._timing
        render_mode = config.pop("render_mode", None)
        if render_mode is not None:
            _config.choice("render_mode", render_mode, tuple(_METADATA["render_modes"]))
        self.render_mode = render_mode
        self.observation_format = _config.choice(
            "observation_format", config.pop("observation_format", "index"), ("index", "digits")
        )
        self.reward_mode = _config.choice("reward", config.pop("reward", "local"), ("local", "global"))
        record = _config.optional_bool("record", config.pop("record", False))
        self.render_scale = _config.as_uint("render_scale", config.pop("render_scale", 16), 256)
        seed = _config.seed_of(config)
        self._core = Episode(seed=seed, record=record, world=_config.world_of(config))
        self.task = self._core.task
        self._tasked = self.task != "locomotion"
        core = self._core
        self.num_modules = n = core.n
        self.turns = core.turns
        self.possible_agents = [f"module_{i}" for i in range(n)]
        self._names = self.possible_agents
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        size = core.observation_size
        if self.observation_format == "index":
            self.observation_spaces = {a: Discrete(size) for a in self.possible_agents}
            # Numpy scalars are immutable: one shared object per index is safe
            # and saves an allocation per observation.
            self._obs_values = [np.int64(i) for i in range(size)]
        else:
            base = 2 if size == 256 else 3
            self.observation_spaces = {a: MultiDiscrete([base] * 8) for a in self.possible_agents}
        self.action_spaces = {a: Discrete(9) for a in self.possible_agents}
        self.agents: List[str] = []

    def observation_space(self, agent: str) -> gymnasium.spaces.Space:
        """``Discrete(256)`` (binary), ``Discrete(6561)`` (ternary) or, with
        ``observation_format="digits"``, ``MultiDiscrete([2 or 3] * 8)`` of the
        neighbour codes N, NE, E, SE, S, SW, W, NW."""
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> gymnasium.spaces.Space:
        """``Discrete(9)``: N, NE, E, SE, S, SW, W, NW, NOP."""
        return self.action_spaces[agent]

    def _observe_index(self, i: int) -> Any:
        if self.observation_format == "index":
            return self._obs_values[self._core.observe(i)]
        return self._core.digits(i)

    def render(self) -> Any:
        """``"ansi"``: an ASCII picture (``o`` module, ``#`` obstacle, ``=``
        ground); ``"rgb_array"``: an (H, W, 3) uint8 image of the same window,
        ``render_scale`` pixels per cell (its size follows the robot)."""
        if self.render_mode is None:
            gymnasium.logger.warn("render() called without a render_mode (give render_mode='ansi' or 'rgb_array')")
            return None
        if self.render_mode == "ansi":
            return self._core.picture()
        return self._core.rgb(self.render_scale)

    def close(self) -> None:
        """Nothing to release (the world is freed with the environment)."""

    def trace(self) -> Optional[str]:
        """The last finished episode as a SPEC section 11 trace (JSON Lines);
        needs ``record=True``."""
        return self._core.trace()

    @property
    def episode(self) -> Episode:
        """The Rust episode (positions, rewards so far, turn order...)."""
        return self._core

    @property
    def timing(self) -> str:
        """The decision timing: ``"sequential"`` (AEC) or ``"turn-start"`` (Parallel)."""
        return self._timing


def _info_of(core: Any) -> Dict[str, Any]:
    """What an episode's end tells each agent: the task, its success (None
    without one), its measure (height, overlap F/N, goal distance) and R."""
    return {"task": core.task, "success": core.success, "measure": core.measure, "episode_reward": float(core.reward)}


class ModlearnAECEnv(_Common, AECEnv):
    """The modlearn world as a PettingZoo AEC environment (SPEC section 6).

    Agents ``module_0 ... module_{N-1}``. :meth:`agent_iter` yields the
    modules in each turn's order (random per turn by default); :meth:`last`
    gives the acting module's observation taken just before it acts, so it
    sees the moves made earlier in the same turn. After ``T`` turns every
    module is truncated (there is no termination).

    Rewards (``reward="local"``, default): a module's reward for an action is
    its own change in ``x`` (-1, 0 or 1: only a module's own moves change its
    ``x``; gravity moves the robot straight down). ``reward="global"``: zero
    until the episode's last action, then every module gets
    ``R = X(T) - X(0)``, the centre-of-mass displacement.

    Config keys: the world keys of ``modlearn run`` (``motion``, ``modules``,
    ``turns``, ``order``, ``observation``, ``ground``, ``scenario`` as a file
    path or map text) and ``seed``; ``render_mode`` (``"ansi"``,
    ``"rgb_array"``), ``observation_format`` (``"index"`` or ``"digits"``),
    ``reward`` (``"local"``, ``"global"``), ``record`` (keep a SPEC trace,
    see :meth:`trace`), ``render_scale``.

    Seeding: ``reset(seed=s)`` seeds the world's generator with ``s``;
    ``reset()`` continues it, so the k-th episode after ``reset(seed=s)``
    equals the CLI's k-th episode of ``modlearn run --seed s`` under the same
    actions (the generator draws only the world's randomness here).
    """

    metadata = _METADATA

    def __init__(self, **config: Any) -> None:
        AECEnv.__init__(self)
        self._setup("aec_env", config)
        self._over = True

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None) -> None:
        """Starts an episode; ``seed`` re-seeds the generator. ``options`` is ignored."""
        if seed is not None:
            seed = _config.as_uint("seed", seed)
        self._core.reset(seed)
        self.agents = self.possible_agents[:]
        self.rewards = {a: 0.0 for a in self.agents}
        self._cumulative_rewards = {a: 0.0 for a in self.agents}
        self.terminations = {a: False for a in self.agents}
        self.truncations = {a: False for a in self.agents}
        self.infos = {a: {} for a in self.agents}
        self.agent_selection = self._names[self._core.current()]
        self._prev = None
        self._over = False
        self._local = [0] * self.num_modules

    def observe(self, agent: str) -> Any:
        """``agent``'s observation now (an ``np.int64`` index, or 8 codes)."""
        if self.observation_format == "index":
            return self._obs_values[self._core.observe(self._index[agent])]
        return self._core.digits(self._index[agent])

    def step(self, action: Any) -> None:
        """The selected module tries ``action`` (an int 0-8; ``None`` once it is truncated).

        A move that is not physically possible is not executed (it is not an
        error). An action outside 0-8 raises ValueError, a non-integer TypeError.
        """
        agent = self.agent_selection
        if self._over:
            self._was_dead_step(action)
            return
        if action is None:
            raise TypeError(f"{agent} is live: step() needs an action 0-8, not None")
        try:
            dx, nxt = self._core.step(action)
        except OverflowError:
            raise ValueError(f"action {action} is outside 0..=8 (0 N, 1 NE, 2 E, 3 SE, 4 S, 5 SW, 6 W, 7 NW, 8 NOP)") from None
        rewards = self.rewards
        if self._tasked and self.reward_mode == "local":
            # A task's local scores (height, distance, on a target) can change
            # for every module at once (a fall): each gets its own change.
            local = self._core.local_rewards
            for i, a in enumerate(self._names):
                rewards[a] = float(local[i] - self._local[i])
                self._cumulative_rewards[a] = 0.0 if a == agent else self._cumulative_rewards[a] + rewards[a]
            self._cumulative_rewards[agent] = rewards[agent]
            self._local = local
        else:
            prev = self._prev
            if prev is not None:
                rewards[prev] = 0.0
            # Only the actor's x changed, so only its reward is non-zero; its
            # cumulative reward restarts now (it was reported by last()).
            r = float(dx) if self.reward_mode == "local" else 0.0
            rewards[agent] = r
            self._cumulative_rewards[agent] = r
        self._prev = agent
        if nxt >= 0:
            self.agent_selection = self._names[nxt]
        else:
            self._end()

    def _end(self) -> None:
        self._over = True
        if self.reward_mode == "global":
            big_r = float(self._core.reward)
            for a in self.agents:
                self.rewards[a] = big_r
                self._cumulative_rewards[a] += big_r
        # A task's success ends the episode (a termination); else the time limit does.
        succeeded = self._core.success is True
        for a in self.agents:
            if succeeded:
                self.terminations[a] = True
            else:
                self.truncations[a] = True
            self.infos[a] = self._task_info()
        self.agent_selection = self.agents[0]


class ModlearnParallelEnv(_Common, ParallelEnv):
    """The modlearn world as a PettingZoo Parallel environment.

    **Differs from the AEC semantics (SPEC section 6):** here every module
    chooses its action from the observation taken at the *start* of the turn;
    the moves then execute one at a time in the turn's order (random per turn
    by default), and a move that has become impossible because of the moves
    before it is not executed. In the AEC environment each module observes
    just before it acts instead, seeing the moves made earlier in the turn.
    This is decision timing ``turn-start`` (SPEC v2 section 6), which the CLI
    and the Rust learners run with ``--timing turn-start``: under the same
    seed and actions the episode (and its trace) is the CLI's.

    :meth:`action_masks` gives every module's physically possible actions at
    the turn's start, the observation time.

    Environments pickle and deep-copy (the Rust episode is restored exactly,
    by replaying its actions from the generator state at its start), so
    SuperSuit's ``concat_vec_envs_v1`` works with any ``num_cpus``.

    One ``step`` is one turn; after ``T`` turns every module is truncated and
    ``agents`` becomes empty. Rewards (``reward="local"``): each module's own
    change in ``x`` during the turn; ``reward="global"``: zero but in the last
    turn, where every module gets ``R = X(T) - X(0)``. Config keys and seeding
    as :class:`ModlearnAECEnv`.
    """

    metadata = _METADATA
    _timing = "turn-start"

    def __init__(self, **config: Any) -> None:
        self._setup("parallel_env", config)

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None):
        """Starts an episode; returns ``(observations, infos)``."""
        if seed is not None:
            seed = _config.as_uint("seed", seed)
        self._core.reset(seed)
        self.agents = self.possible_agents[:]
        self._local = [0] * self.num_modules
        return self._observations(), {a: {} for a in self.agents}

    def action_masks(self) -> Dict[str, np.ndarray]:
        """Every live module's possible actions now (9 bools; NOP always): at
        the turn's start, which is when the modules choose."""
        if not self.agents:
            return {}
        return {a: np.array(m, dtype=bool) for a, m in zip(self._names, self._core.legal_actions_all())}

    def _observations(self) -> Dict[str, Any]:
        if self.observation_format == "index":
            vals = self._obs_values
            return {a: vals[o] for a, o in zip(self._names, self._core.observe_all())}
        return {a: self._core.digits(i) for i, a in enumerate(self._names)}

    def step(self, actions: Dict[str, Any]):
        """One turn: ``actions`` maps every live module to an int 0-8.

        Returns ``(observations, rewards, terminations, truncations, infos)``.
        """
        if not self.agents:
            raise RuntimeError("the episode is over: call reset()")
        if not isinstance(actions, dict):
            raise TypeError(f"actions must be a dict of agent -> action, not {type(actions).__name__}")
        for a in actions:
            if a not in self._index:
                raise ValueError(f"unknown agent {a!r} (agents are module_0 ... module_{self.num_modules - 1})")
        try:
            acts = [actions[a] for a in self._names]
        except KeyError as e:
            raise ValueError(f"no action for {e.args[0]}: every live module acts each turn") from None
        for a, v in zip(self._names, acts):
            if v is None or isinstance(v, (float, str, bool)):
                raise TypeError(f"the action of {a} must be an int 0-8, not {v!r}")
        try:
            dx = self._core.step_turn(acts)
        except OverflowError:
            raise ValueError(f"an action is outside 0..=8: {acts}") from None
        done = self._core.done
        if self.reward_mode == "local" and self._tasked:
            # A task's local scores can change for every module (falls): each gets its own change.
            local = self._core.local_rewards
            rewards = {a: float(now - before) for a, now, before in zip(self._names, local, self._local)}
            self._local = local
        elif self.reward_mode == "local":
            rewards = {a: float(d) for a, d in zip(self._names, dx)}
        else:
            big_r = float(self._core.reward) if done else 0.0
            rewards = {a: big_r for a in self._names}
        obs = self._observations()
        succeeded = done and self._core.success is True
        terms = {a: succeeded for a in self._names}
        truncs = {a: done and not succeeded for a in self._names}
        infos = {a: (self._task_info() if done else {}) for a in self._names}
        if done:
            self.agents = []
        return obs, rewards, terms, truncs, infos


def aec_env(**config: Any) -> ModlearnAECEnv:
    """A PettingZoo AEC environment; see :class:`ModlearnAECEnv` for the keys."""
    return ModlearnAECEnv(**config)


def parallel_env(**config: Any) -> ModlearnParallelEnv:
    """A PettingZoo Parallel environment; see :class:`ModlearnParallelEnv`.

    Unlike :func:`aec_env`, all modules choose from the observation at the
    start of the turn, then the moves execute in the turn's order (a move
    that became impossible is not executed).
    """
    return ModlearnParallelEnv(**config)
