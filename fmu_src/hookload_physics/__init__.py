"""Physics of the hook-load model (Glomstad 2012; Mme et al. 2012), shared by the hook-load
FMU, the linear analysis and the tests."""
from .model import HookLoadModel, StringState
from .parameters import DEFAULTS, VARIABLES

__all__ = ["HookLoadModel", "StringState", "DEFAULTS", "VARIABLES"]
