"""Checks of the config keys shared by every entry point.

Every key is checked by name (unknown key -> TypeError, like an unexpected
keyword argument, listing the known keys) and by type (-> TypeError); values
are then checked by the Rust core (-> ValueError with the CLI's message).
"""

from __future__ import annotations

import numbers
import operator
import os
from typing import Any, Dict, Iterable, List, Tuple

from ._modlearn import learn_options as _learn_options
from ._modlearn import world_keys as _world_keys

#: The world keys of ``modlearn run`` (and every other command), from the
#: Rust layer both front ends share: ``(key, kind, choices)``.
_WORLD = tuple(_world_keys())
WORLD_KEYS = tuple(k for k, _, _ in _WORLD)

#: Every learning option with a keyword argument, from the one place it is
#: declared (``LearnConfig`` in the Rust crate ``modlearn-learn``):
#: ``(keyword, TOML key, kind, choices, doc, default)``.
LEARN_OPTIONS = tuple(_learn_options())

#: The learning keys of ``modlearn train``: the options, and ``preset``.
LEARN_KEYS = tuple(o[0] for o in LEARN_OPTIONS) + ("preset",)

#: World keys written as a flag's text, or as Python values: ``sensors`` as
#: ``"gradient8,target"`` or a list of names, ``goal`` as ``"12,0"`` or ``(12, 0)``.
_TEXT_KEYS = {k for k, kind, _ in _WORLD if kind == "text"}

_STR_KEYS = {k for k, kind, _ in _WORLD if kind == "choice"} | {
    o[0] for o in LEARN_OPTIONS if o[2] in ("choice", "str")
} | {"preset"}
_UINT_KEYS = {k for k, kind, _ in _WORLD if kind == "uint"} | {o[0] for o in LEARN_OPTIONS if o[2] == "uint"} | {
    "episodes", "threads", "seed",
}
_FLOAT_KEYS = {o[0] for o in LEARN_OPTIONS if o[2] == "float"}
_LIST_KEYS = {o[0] for o in LEARN_OPTIONS if o[2] == "uint_list"}
_U64_MAX = 2**64 - 1
_U32_MAX = 2**32 - 1
# As the Rust core (src/limits.rs) and the CLI: each seed keeps its rewards and policy.
MAX_SEEDS = 1_000_000


def check_keys(config: Dict[str, Any], known: Iterable[str], what: str) -> None:
    """Raises TypeError naming the first key of ``config`` not in ``known``."""
    known = tuple(known)
    for key in config:
        if key not in known:
            raise TypeError(
                f"{what}: unknown config key {key!r} (known keys: {', '.join(sorted(known))})"
            )


def as_uint(key: str, value: Any, maximum: int = _U64_MAX) -> int:
    """An integer in ``0..=maximum`` (bools and floats refused)."""
    if isinstance(value, bool):
        raise TypeError(f"{key} must be an int, not bool ({value!r})")
    try:
        v = operator.index(value)
    except TypeError:
        raise TypeError(f"{key} must be an int, not {type(value).__name__} ({value!r})") from None
    if v < 0 or v > maximum:
        raise ValueError(f"{key} must be in 0..={maximum}, not {v}")
    return v


def as_float(key: str, value: Any) -> float:
    """A real number (bools and strings refused)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{key} must be a number, not {type(value).__name__} ({value!r})")
    return float(value)


def as_str(key: str, value: Any) -> str:
    if not isinstance(value, str):
        raise TypeError(f"{key} must be a str, not {type(value).__name__} ({value!r})")
    return value


def scenario_source(value: Any) -> Tuple[str, str]:
    """``(name, text)`` of a scenario given as a path or as map text.

    A ``str`` holding a newline is the map itself; any other ``str`` or an
    ``os.PathLike`` is a file path.
    """
    if isinstance(value, str) and "\n" in value:
        return ("<scenario>", value)
    if isinstance(value, (str, os.PathLike)):
        path = os.fspath(value)
        try:
            with open(path, encoding="utf-8") as f:
                return (str(path), f.read())
        except FileNotFoundError:
            raise ValueError(
                f"cannot read scenario {path}: no such file (a scenario given as map text must contain a newline)"
            ) from None
        except OSError as e:
            raise ValueError(f"cannot read scenario {path}: {e}") from None
    raise TypeError(f"scenario must be a path or the map's text, not {type(value).__name__}")


def _is_folder(value: Any) -> bool:
    if isinstance(value, str) and "\n" in value:
        return False
    return isinstance(value, (str, os.PathLike)) and os.path.isdir(os.fspath(value))


def scenario_sources(value: Any) -> List[Tuple[str, str]]:
    """Every scenario of a world family: a list of paths or map texts, any
    folder standing for its ``*.txt`` files sorted by name (as the CLI's
    ``--scenario DIR``)."""
    items = list(value) if isinstance(value, (list, tuple)) else [value]
    if not items:
        raise ValueError("scenario is an empty list (leave it out for flat ground)")
    out: List[Tuple[str, str]] = []
    for v in items:
        if _is_folder(v):
            d = os.fspath(v)
            names = sorted(
                n for n in os.listdir(d)
                if n.endswith(".txt") and not n.startswith(".") and os.path.isfile(os.path.join(d, n))
            )
            if not names:
                raise ValueError(f"the folder {d} holds no scenario (*.txt) file")
            out.extend(scenario_source(os.path.join(d, n)) for n in names)
        else:
            out.append(scenario_source(v))
    return out


def family_of(config: Dict[str, Any]) -> Dict[str, Any]:
    """Takes a world family's keys out of ``config``: ``scenario`` as a list or
    a folder (-> ``scenarios``), ``modules`` as ``"4..25"`` / ``"4,9"``
    (-> ``sizes_text``) or a list (-> ``sizes``). One scenario file and one
    ``int`` size stay in ``config``: they are one world."""
    fam: Dict[str, Any] = {}
    sc = config.get("scenario")
    if sc is not None and (isinstance(sc, (list, tuple)) or _is_folder(sc)):
        fam["scenarios"] = scenario_sources(config.pop("scenario"))
    m = config.get("modules")
    if isinstance(m, str):
        fam["sizes_text"] = config.pop("modules")
    elif isinstance(m, (list, tuple)):
        sizes = uint_list("modules", config.pop("modules"))
        if not sizes:
            raise ValueError("modules is an empty list")
        fam["sizes"] = sizes
    return fam


def typed(config: Dict[str, Any]) -> Dict[str, Any]:
    """The config with every value checked and converted for the Rust core."""
    out: Dict[str, Any] = {}
    for key, value in config.items():
        if value is None:
            continue
        if key in _STR_KEYS:
            out[key] = as_str(key, value)
        elif key in ("turns",):
            out[key] = as_uint(key, value, _U32_MAX)
        elif key in _UINT_KEYS:
            out[key] = as_uint(key, value)
        elif key in _FLOAT_KEYS:
            out[key] = as_float(key, value)
        elif key == "scenario":
            out[key] = scenario_source(value)
        elif key in _LIST_KEYS:
            out[key] = uint_list(key, value)
        elif key in _TEXT_KEYS:
            out[key] = text_value(key, value)
        else:
            out[key] = value
    return out


def text_value(key: str, value: Any) -> str:
    """A value in its flag's text: a str as it is, a list of names or numbers joined by commas."""
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple)) and all(isinstance(v, (str, int)) and not isinstance(v, bool) for v in value):
        return ",".join(str(v) for v in value)
    raise TypeError(f"{key} must be a str or a list, not {type(value).__name__} ({value!r})")


def uint_list(key: str, value: Any) -> List[int]:
    if isinstance(value, (str, bytes)) or not isinstance(value, Iterable):
        raise TypeError(f"{key} must be a list of ints, not {type(value).__name__}")
    return [as_uint(f"{key}[{i}]", v) for i, v in enumerate(value)]


def parse_seeds(value: Any) -> List[int]:
    """Seeds as a list of ints, or as the CLI writes them: ``"1..20"``, ``"1..=20"``, ``"1,5,9"``."""
    if isinstance(value, str):
        s = value.strip()
        bad = ValueError(f"{value!r} is not a seed list (write '1..20', '1..=20' or '1,5,9')")
        if ".." in s:
            a, b = s.split("..", 1)
            b = b[1:] if b.startswith("=") else b
            try:
                lo, hi = int(a.strip()), int(b.strip())
            except ValueError:
                raise bad from None
            if hi < lo:
                raise ValueError(f"empty seed range {value!r}")
            if hi - lo + 1 > MAX_SEEDS:
                raise ValueError(f"{hi - lo + 1} seeds is more than the limit of {MAX_SEEDS} seeds")
            return [as_uint("seed", x) for x in range(lo, hi + 1)]
        try:
            return [as_uint("seed", int(x.strip())) for x in s.split(",")]
        except ValueError:
            raise bad from None
    seeds = uint_list("seeds", value)
    if not seeds:
        raise ValueError("seeds is empty")
    return seeds


def seed_of(config: Dict[str, Any], default: int = 1) -> int:
    seed = config.pop("seed", None)
    return default if seed is None else as_uint("seed", seed)


def choice(key: str, value: Any, options: Tuple[str, ...]) -> str:
    as_str(key, value)
    if value not in options:
        raise ValueError(f"unknown {key} {value!r} (expected one of: {', '.join(options)})")
    return value


def optional_bool(key: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise TypeError(f"{key} must be True or False, not {type(value).__name__}")
    return value


def world_of(config: Dict[str, Any]) -> Dict[str, Any]:
    """The world keys of ``config``, checked and converted for the Rust core."""
    return typed({k: config[k] for k in WORLD_KEYS if k in config})


def learn_of(config: Dict[str, Any]) -> Dict[str, Any]:
    """The learning options of ``config`` (not ``preset``), checked and converted."""
    return typed({o[0]: config[o[0]] for o in LEARN_OPTIONS if o[0] in config})
