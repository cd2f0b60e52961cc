"""Building a ``teevtol.World`` from paths, names or nothing (the shipped
assets), so that ``gym.make("teevtol/UrbanWind-v0")`` needs no arguments.

The shipped assets are found at ``$TEEVTOL_ASSETS`` (a folder holding
``winds/`` and ``od/``), else in ``assets/`` of the working directory or one
of its parents, else in the source tree the bindings were built from.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path

from . import _teevtol

DEFAULT_OD = "od/helsinki.json"


def assets_dir() -> Path:
    """The folder with ``winds/*.h5`` and ``od/helsinki.json`` (see module doc)."""
    tried = []
    env = os.environ.get("TEEVTOL_ASSETS")
    if env:
        p = Path(env)
        if (p / "winds").is_dir():
            return p
        raise FileNotFoundError(f"TEEVTOL_ASSETS={env}: expected a folder with winds/ and od/ inside")
    cwd = Path.cwd().resolve()
    for d in (cwd, *cwd.parents, Path(_teevtol.SOURCE_ROOT).resolve()):
        p = d / "assets"
        tried.append(str(p))
        if (p / "winds").is_dir() and (p / DEFAULT_OD).is_file():
            return p
    raise FileNotFoundError(
        "no shipped assets found (looked for assets/winds and assets/od/helsinki.json in "
        + ", ".join(tried[:3]) + ", ...); set TEEVTOL_ASSETS or pass wind= and od="
    )


def wind_paths(wind=None) -> list[Path]:
    """Wind asset paths from ``wind``: None (the 20 paper fields of the
    shipped assets), a field name (``"D090-S08"``), a file, a folder (its
    ``*.h5``), or a sequence of those."""
    if wind is None:
        wind = list(_teevtol.PAPER_FIELDS)
    if isinstance(wind, (str, os.PathLike)):
        wind = [wind]
    if not isinstance(wind, Sequence):
        raise TypeError(f"wind must be None, a path, a field name or a sequence of them; got {type(wind).__name__}")
    out: list[Path] = []
    for w in wind:
        p = Path(w)
        if p.is_dir():
            found = sorted(p.glob("*.h5"))
            if not found:
                raise FileNotFoundError(f"{p}: no *.h5 wind assets in this folder")
            out.extend(found)
        elif p.suffix == "" and not p.exists() and isinstance(w, str) and "/" not in w:
            out.append(assets_dir() / "winds" / f"{w}.h5")  # a field name
        else:
            out.append(p)
    return out


def load_world(wind=None, od=None, config=None):
    """A ``World`` from ``wind`` (see :func:`wind_paths`) and ``od`` (None: the
    shipped OD set; else a path); ``config`` as everywhere."""
    od_path = Path(od) if od is not None else assets_dir() / DEFAULT_OD
    return _teevtol.World.from_assets(wind_paths(wind), od_path, config=config)


def load_config(config=None, strategy=None) -> dict:
    """The effective flight config (defaults, then ``config``: None, a dict or
    a TOML/JSON path, then ``strategy``) as a dict, parsed and checked by Rust."""
    return json.loads(_teevtol.load_config_json(config, strategy))
