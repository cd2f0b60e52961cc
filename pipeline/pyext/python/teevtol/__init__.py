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
    OBS_NAMES,
    OBS_SLICES,
    OBS_VERSION,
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
    paper_name,
)
from .envs import INFO_KEY, UrbanWindEnv, UrbanWindVectorEnv
from .worlds import assets_dir, load_config, load_world

OBS_NAMES = tuple(OBS_NAMES)
# The observation's named ranges (flight::obs): cell, dest, obstacle, position,
# wind, energy_remaining, energy_history -> slice. Read columns through these.
OBS_SLICES = _MappingProxyType(dict(OBS_SLICES))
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
    "OBS_NAMES",
    "OBS_SLICES",
    "OBS_VERSION",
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
