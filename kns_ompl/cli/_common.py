"""Helpers shared by the subcommands: parameter parsing, JSON output, file arguments."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from ..errors import ConfigError

__all__ = ["parse_value", "parse_assignments", "print_json", "check_output_file", "jsonable"]


def parse_value(text: str):
    """``"3"`` -> 3, ``"0.5"`` -> 0.5, ``"true"`` -> True, anything else stays a string."""
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    for cast in (int, float):
        try:
            value = cast(text)
        except ValueError:
            continue
        if isinstance(value, float) and not math.isfinite(value):
            raise ConfigError(f"value {text!r} is not a finite number")
        return value
    return text


def parse_assignments(items: list[str] | None, what: str = "--param") -> dict:
    """``["range=2", "goal_bias=0.1"]`` -> ``{"range": 2, "goal_bias": 0.1}``."""
    out = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise ConfigError(f"{what} {item!r}: expected NAME=VALUE")
        out[key.strip()] = parse_value(value)
    return out


def jsonable(value):
    """Convert numpy scalars/arrays and non-finite floats for strict JSON (inf -> null)."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def print_json(obj) -> None:
    json.dump(jsonable(obj), sys.stdout, indent=None, separators=(",", ":"), allow_nan=False)
    sys.stdout.write("\n")


def check_output_file(path: str | None, suffixes=(".png", ".svg", ".pdf")) -> Path | None:
    """Validate an output file argument: known suffix, parent creatable; returns a Path or None."""
    if path is None:
        return None
    p = Path(path)
    if p.suffix.lower() not in suffixes:
        raise ConfigError(f"output file {path!r}: unsupported type; use one of {', '.join(suffixes)}")
    if p.exists() and p.is_dir():
        raise ConfigError(f"output file {path!r} is a directory")
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"output file {path!r}: cannot create its folder: {exc.strerror}") from None
    return p
