"""Registry of scene presets: name -> (parameter dataclass, builder).

A preset is a function ``build(spec, rng) -> Scene`` plus a frozen dataclass
of its parameters (``spec.content.params``). ``render-scenes --scene NAME``
picks one by name.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

_REGISTRY: dict[str, Preset] = {}


@dataclass(frozen=True)
class Preset:
    name: str
    params_cls: type
    build: Callable[[Any, Any], Any]
    description: str


def register(name: str, params_cls: type, description: str) -> Callable:
    """Decorator registering ``build(spec, rng) -> Scene`` under ``name``."""

    def deco(fn: Callable) -> Callable:
        _REGISTRY[name] = Preset(name, params_cls, fn, description)
        return fn

    return deco


def _load() -> None:
    # Import every preset module (a module imported directly, e.g. for a
    # helper function, must not hide the others). Imports are cached.
    from scenes.presets import calibration, lake, marina, open_water, park, river  # noqa: F401


def preset_names() -> list[str]:
    _load()
    return sorted(_REGISTRY)


def get_preset(name: str) -> Preset:
    _load()
    try:
        return _REGISTRY[name]
    except KeyError:
        known = ", ".join(sorted(_REGISTRY))
        raise ValueError(f"unknown scene preset {name!r} (known: {known})") from None
