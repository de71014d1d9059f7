"""The FraDIA configuration file of thesis Appendix A.1 (Table 3), read as session settings.

The file is ``key=value`` lines, ``#`` comment lines and blank lines; values are read as C's
``strtod`` reads them, so text after the number is ignored ("a=7.0 cm" is 7.0). Two things the
original left implicit are made explicit here (docs/session-format.md, spots.cfg):

* the red hue box ``hc_min=20 hc_max=350`` passes the band *through 0* (h <= 20 or h >= 350),
  written ``h: [350, 20]`` in session.yaml; the green box is an ordinary band;
* a second ``key=`` after the number on one line is an error, not "trailing text": silently
  dropping a setting is worse than refusing the file.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from ..core.errors import SessionError
from ..core.io import read_regular
from .limits import MAX_SPOTS_CFG_BYTES
from .model import Detection

# colour-box keys -> (colour, channel, end index); z = zielone (green), c = czerwona (red)
_BOX_KEYS = {
    f"{ch}{col[0]}_{end}": (colour, ch, i)
    for colour, col in (("green", "z"), ("red", "c"))
    for ch in "hsv"
    for i, end in enumerate(("min", "max"))
}
# other keys -> (section, setting, type)
_SCALAR_KEYS = {
    "max_count": ("detection", "max_count", int),
    "min_size": ("detection", "min_size", int),
    "max_size": ("detection", "max_size", int),
    "a": ("plate", "side", float),
    "fx": ("camera", "fx", float),
    "fy": ("camera", "fy", float),
    "dx": ("camera", "cx", float),
    "dy": ("camera", "cy", float),
    "pic_count": ("capture", "pic_count", int),
    "max_error": ("capture", "max_error", float),
    "max_pic": ("capture", "max_pic", int),
}
KEYS = (*_BOX_KEYS, *_SCALAR_KEYS)
# smallest and largest possible value; keys not listed must be positive
_BOUNDS = {
    **{k: (0, 360 if ch == "h" else 255) for k, (_, ch, _) in _BOX_KEYS.items()},
    "max_count": (4, None),  # fewer than the plate's four dots can never pass
    "min_size": (1, None),
    "max_size": (1, None),
    "pic_count": (1, None),
    "max_pic": (1, None),
}
CM_PER_M = 100.0
_NUMBER = re.compile(r"\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)")


def read_legacy_config(path) -> dict:
    """Settings from a FraDIA ``spots.cfg`` in the shape `spotcal.session.load.load_session` merges.

    Returns only what the file sets: ``{"camera": {fx, fy, cx, cy}, "plate": {"side"} (metres),
    "detection": {"green"/"red": {h, s, v}, min_size, max_size, max_count},
    "capture": {pic_count, max_error, max_pic}}``. Raises `SessionError` naming the file and line.
    """
    path = Path(path)
    text = read_regular(path, MAX_SPOTS_CFG_BYTES).decode("utf-8", errors="replace")  # comments: any code page
    values, lines = {}, {}
    for number, line in enumerate(text.splitlines(), start=1):
        parsed = _parse_line(line, path, number)
        if parsed is None:
            continue
        key, value = parsed
        if key in values:
            raise SessionError(path, f"'{key}' set again (first on line {lines[key]})", number)
        values[key], lines[key] = value, number
    return _settings(values, lines, path)


def _parse_line(line: str, path: Path, number: int):
    stripped = line.strip()
    if not stripped or stripped.startswith("#"):
        return None
    key, eq, rest = stripped.partition("=")
    key = key.strip()
    if not eq or not key:
        raise SessionError(path, f"expected key=value, got {_quote(stripped)}", number)
    if key not in KEYS:
        raise SessionError(path, f"unknown key {_quote(key)}; known keys: {', '.join(KEYS)}", number)
    match = _NUMBER.match(rest)
    if match is None:
        raise SessionError(path, f"{key}: {_quote(rest.strip())} is not a number", number)
    if "=" in rest[match.end() :]:
        raise SessionError(
            path, "one key=value per line (thesis Appendix A.1); found another '=' after the number", number
        )
    return key, _checked_value(key, float(match.group(1)), path, number)


def _checked_value(key: str, value: float, path: Path, number: int):
    if not math.isfinite(value):
        raise SessionError(path, f"{key}: {value} is not a finite number", number)
    if key in _SCALAR_KEYS and _SCALAR_KEYS[key][2] is int:
        if value != int(value):
            raise SessionError(path, f"{key} must be a whole number, got {value:g}", number)
        value = int(value)
    lo, hi = _BOUNDS.get(key, (None, None))
    if lo is None and not value > 0:
        raise SessionError(path, f"{key} must be positive, got {value:g}", number)
    if lo is not None and value < lo:
        raise SessionError(path, f"{key}={value:g} is below its smallest possible value {lo}", number)
    if hi is not None and value > hi:
        raise SessionError(path, f"{key}={value:g} is above its largest possible value {hi}", number)
    return value


def _settings(values: dict, lines: dict, path: Path) -> dict:
    out: dict = {}
    for key, (section, name, _) in _SCALAR_KEYS.items():
        if key in values:
            value = values[key] / CM_PER_M if key == "a" else values[key]
            out.setdefault(section, {})[name] = value
    for colour in ("green", "red"):
        box = _box(values, lines, colour, path)
        if box:
            out.setdefault("detection", {})[colour] = box
    det = out.get("detection", {})
    if det.get("min_size", 0) > det.get("max_size", float("inf")):
        raise SessionError(path, f"min_size {det['min_size']} > max_size {det['max_size']}", lines["max_size"])
    cap = out.get("capture", {})
    if cap.get("pic_count", 0) > cap.get("max_pic", float("inf")):
        raise SessionError(
            path,
            f"pic_count {cap['pic_count']} > max_pic {cap['max_pic']}: no pose could ever finish",
            lines["max_pic"],
        )
    return out


def _box(values: dict, lines: dict, colour: str, path: Path) -> dict:
    """The channels of one colour box the file mentions, the other end from the thesis defaults."""
    default = getattr(Detection(), colour)
    legacy_default = {"red": {"h": (20, 350)}}.get(colour, {})  # the thesis file's red hue, as written
    box = {}
    for ch in "hsv":
        keys = [k for k, spec in _BOX_KEYS.items() if spec[:2] == (colour, ch)]
        if not any(k in values for k in keys):
            continue
        lo, hi = (values.get(k, legacy_default.get(ch, getattr(default, ch))[i]) for i, k in enumerate(keys))
        if colour == "red" and ch == "h":
            box[ch] = [max(lo, hi), min(lo, hi)]  # the band through 0, whichever way round
        elif lo > hi:
            raise SessionError(
                path, f"{keys[0]} {lo:g} > {keys[1]} {hi:g}: the box passes nothing", max(lines.get(k, 0) for k in keys)
            )
        else:
            box[ch] = [lo, hi]
    return box


def _quote(text: str, limit: int = 40) -> str:
    return repr(text if len(text) <= limit else text[:limit] + "...")
