"""Type stubs of the compiled core ``modlearn._modlearn`` (see src/*.rs)."""

from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Scenario = Tuple[str, str]  # (name for messages, map text)
_Cell = Tuple[int, int]
#: World keyword arguments (the world keys of ``modlearn run``), checked by ``_config``.
_World = Dict[str, Union[int, str, _Scenario]]

class Episode:
    """One world stepped one module action at a time (the generator draws only
    the world's randomness, in run_episode's order)."""

    def __init__(self, seed: int = 1, record: bool = False, world: Optional[_World] = None, **world_keys: Any) -> None: ...
    def reset(self, seed: Optional[int] = None) -> None: ...
    def state_json(self) -> str:
        """The episode's state (settings, generator, actions) as JSON."""
    @staticmethod
    def from_state(state: str) -> "Episode":
        """The episode of a state_json(), exactly as it was (also pickle's way)."""
    def __deepcopy__(self, memo: object) -> "Episode": ...
    def legal_actions_all(self) -> List[List[bool]]:
        """Every module's 9 possible-action flags now, by id."""
    def current(self) -> int:
        """The next module to act, or -1 once the episode is over."""
    def observe(self, m: int) -> int: ...
    def digits(self, m: int) -> npt.NDArray[np.int64]: ...
    def observe_all(self) -> List[int]: ...
    def step(self, action: int) -> Tuple[int, int]:
        """Returns (the actor's x change, the next actor or -1)."""
    def step_turn(self, actions: Sequence[int]) -> List[int]:
        """A whole turn, actions by module id; returns each module's x change."""
    def legal_actions(self) -> List[bool]: ...
    def last_event(self) -> Optional[Tuple[int, int, int, int, bool, _Cell, _Cell, int]]: ...
    def trace(self) -> Optional[str]: ...
    def picture(self) -> str: ...
    def rgb(self, scale: int = 16) -> npt.NDArray[np.uint8]: ...
    @property
    def n(self) -> int: ...
    @property
    def turns(self) -> int: ...
    @property
    def turn(self) -> int: ...
    @property
    def slot(self) -> int: ...
    @property
    def done(self) -> bool: ...
    @property
    def task(self) -> str: ...
    @property
    def success(self) -> Optional[bool]: ...
    @property
    def measure(self) -> Optional[float]: ...
    @property
    def reward(self) -> float: ...
    @property
    def local_rewards(self) -> List[int]: ...
    @property
    def order(self) -> List[int]: ...
    @property
    def positions(self) -> List[_Cell]: ...
    @property
    def obstacles(self) -> List[_Cell]: ...
    @property
    def start_cells(self) -> List[_Cell]: ...
    @property
    def motion(self) -> str: ...
    @property
    def observation(self) -> str: ...
    @property
    def ground(self) -> str: ...
    @property
    def timing(self) -> str: ...
    @property
    def order_mode(self) -> str: ...
    @property
    def observation_size(self) -> int: ...

class VecEnvCore:
    def __init__(
        self,
        num_envs: int,
        seed: int = 1,
        parallel: bool = False,
        digits: bool = False,
        global_reward: bool = False,
        threads: bool = True,
        world: Optional[_World] = None,
        **world_keys: Any,
    ) -> None: ...
    def reset(self) -> object: ...
    def step(
        self, actions: npt.NDArray[np.int64]
    ) -> Tuple[npt.NDArray[np.int64], npt.NDArray[np.float64], npt.NDArray[np.bool_], npt.NDArray[np.int64]]: ...
    def step_turn(
        self, actions: npt.NDArray[np.int64]
    ) -> Tuple[npt.NDArray[np.int64], npt.NDArray[np.float64], npt.NDArray[np.bool_]]: ...
    def step_turn_final(
        self, actions: npt.NDArray[np.int64]
    ) -> Tuple[npt.NDArray[np.int64], npt.NDArray[np.float64], npt.NDArray[np.bool_], npt.NDArray[np.int64]]:
        """As step_turn, plus the last observations of the worlds that ended."""
    def episode_returns(self) -> npt.NDArray[np.float64]: ...
    def episode_counts(self) -> npt.NDArray[np.uint64]: ...
    def positions(self, i: int) -> List[_Cell]: ...
    def rgb(self, i: int, scale: int = 16) -> npt.NDArray[np.uint8]: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def n(self) -> int: ...
    @property
    def observation_size(self) -> int: ...
    @property
    def turns(self) -> int: ...
    @property
    def timing(self) -> str: ...

def train(
    *,
    episodes: int = 20000,
    seeds: List[int] = ...,
    threads: int = 0,
    with_rewards: bool = False,
    with_policy: bool = False,
    preset: Optional[str] = None,
    learn: Optional[Dict[str, Any]] = None,
    world: Optional[_World] = None,
    scenarios: Optional[List[_Scenario]] = None,
    sizes: Optional[str] = None,
) -> str:
    """Trains as ``modlearn train``; returns summary.json's text. ``learn``:
    the learning options by keyword (see :func:`learn_options`)."""

def run(
    *,
    controller_name: str,
    controller: Optional[str] = None,
    table: Optional[Sequence[int]] = None,
    episodes: int = 1000,
    seed: int = 1,
    trace: bool = False,
    world: Optional[_World] = None,
) -> Tuple[str, Optional[str]]: ...

def gait_table(name: str, motion: str = "free", observation: str = "binary") -> List[int]: ...

def learn_options() -> List[Tuple[str, str, str, List[str], str, str]]:
    """Every learning option with a keyword argument: ``(keyword, TOML key,
    kind, choices, doc, default)``, from the Rust ``LearnConfig``."""

def world_keys() -> List[Tuple[str, str, List[str]]]:
    """Every world key: ``(key, kind, choices)``."""

__version__: str
