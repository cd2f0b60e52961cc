"""teevtol: the Rust eVTOL flight environment for Gymnasium.

All physics, rewards and costs are computed in Rust (``teevtol._teevtol``);
this package only adapts them to the Gymnasium API. See README.md beside
the crate for the full API.
"""

import json as _json
from types import MappingProxyType as _MappingProxyType

import gymnasium as _gym

from ._teevtol import (
    ACTION_OFFSETS,
    N_ACTIONS,
    OBS_DIM,
    OBS_DIM_V2,
    OBS_DIM_V3,
    OBS_DIM_V4,
    OBS_DIMS,
    OBS_NAMES,
    OBS_NAMES_OF,
    OBS_SLICES,
    OBS_VERSION,
    OBS_VERSIONS,
    PAPER_FIELDS,
    STAGE_NAMES,
    STAY_ACTION,
    STRATEGIES,
    TABLE1_FIELDS,
    TABLE2_FIELDS,
    TERMINATION_NAMES,
    BatchEnv,
    FlightEnv,
    World,
    action_index,
    default_config_json,
    gap_pct,
    obs_version_of_width,
    paper_name,
)
from .envs import INFO_KEY, UrbanWindEnv, UrbanWindVectorEnv
from .worlds import assets_dir, load_config, load_world

OBS_NAMES = tuple(OBS_NAMES)
# The observation's named ranges (flight::obs): cell, dest, obstacle, position,
# wind, energy_remaining, energy_history (layout 1, 22 entries), then layout
# 2's move_energy, move_legal, last_move (79 entries) -> slice. Layout 1 is
# layout 2's prefix. Read columns through these.
OBS_SLICES = _MappingProxyType(dict(OBS_SLICES))
OBS_VERSIONS = tuple(OBS_VERSIONS)
# Length and entry names of each layout version.
OBS_DIMS = _MappingProxyType(dict(OBS_DIMS))
OBS_NAMES_OF = _MappingProxyType({v: tuple(n) for v, n in OBS_NAMES_OF.items()})
STRATEGIES = tuple(STRATEGIES)
STAGE_NAMES = tuple(STAGE_NAMES)
TERMINATION_NAMES = tuple(TERMINATION_NAMES)
PAPER_FIELDS = tuple(PAPER_FIELDS)
TABLE1_FIELDS = tuple(TABLE1_FIELDS)
TABLE2_FIELDS = tuple(TABLE2_FIELDS)
ACTION_OFFSETS.flags.writeable = False


def default_config():
    """The default flight config as a dict (``{"energy": ..., "env": ...}``)."""
    return _json.loads(default_config_json())


ENV_ID = "teevtol/UrbanWind-v0"
if ENV_ID not in _gym.registry:
    _gym.register(id=ENV_ID, entry_point="teevtol.envs:UrbanWindEnv",
                  vector_entry_point="teevtol.envs:UrbanWindVectorEnv")

__all__ = [
    "ACTION_OFFSETS",
    "N_ACTIONS",
    "OBS_DIM",
    "OBS_DIM_V2",
    "OBS_DIM_V3",
    "OBS_DIM_V4",
    "OBS_DIMS",
    "OBS_NAMES",
    "OBS_NAMES_OF",
    "OBS_SLICES",
    "OBS_VERSION",
    "OBS_VERSIONS",
    "obs_version_of_width",
    "PAPER_FIELDS",
    "STAGE_NAMES",
    "STAY_ACTION",
    "STRATEGIES",
    "TABLE1_FIELDS",
    "TABLE2_FIELDS",
    "TERMINATION_NAMES",
    "ENV_ID",
    "INFO_KEY",
    "BatchEnv",
    "FlightEnv",
    "World",
    "UrbanWindEnv",
    "UrbanWindVectorEnv",
    "paper_name",
    "action_index",
    "assets_dir",
    "default_config",
    "gap_pct",
    "load_config",
    "load_world",
]
