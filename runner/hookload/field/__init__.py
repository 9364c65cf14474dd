"""Readers of recorded rig data: time logs, trajectory, wellbore geometry and tubulars, from the
project's CSV and JSON tables or from WITSML 1.4.1.1 files, in SI units."""
from .logs import CHANNEL_UNITS, DEFAULT_MNEMONICS, REQUIRED, TimeLog, read_time_log
from .sources import FieldDataError
from .wellbore import (HoleSection, Trajectory, TubularComponent, read_trajectory, read_tubulars,
                       read_wellbore_geometry)

__all__ = ["CHANNEL_UNITS", "DEFAULT_MNEMONICS", "REQUIRED", "FieldDataError", "HoleSection", "TimeLog",
           "Trajectory", "TubularComponent", "read_time_log", "read_trajectory", "read_tubulars",
           "read_wellbore_geometry"]
