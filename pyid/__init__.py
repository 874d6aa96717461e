"""pyid: closed-loop identification and LQ control design on FMU plants.

The modified dual Youla-Kucera scheme (docs/method.md) run on a Co-Simulation FMU in a
step-synchronous loop with a discrete LQ controller. The names below are the public API; the
modules (``pyid.yk``, ``pyid.design``, ...) hold the rest. ``import pyid`` imports neither
matplotlib, nor dask, nor python-control (``to_tf`` imports python-control when called).

Examples
--------
>>> import pyid
>>> G = pyid.Model.of([1, 1 / 300], [-2 / 300])          # K per cm³/s, time in s
>>> C = pyid.lq_design(G.a, G.b, mu=1.0, phi=1e6, observer=-0.003)
>>> Cd = pyid.discretise(C, Ts=1.0, u_min=-1.5, u_max=0.8)
>>> Cd.to_tf().dt
1.0
"""
__version__ = "0.2.0"

from .errors import PyidError  # noqa: E402
from .scenario import Scenario, load_scenario  # noqa: E402
from .yk import Identification, Model, identify  # noqa: E402
from .design import Controller, lq_design  # noqa: E402
from .controller import DiscreteController, discretise  # noqa: E402
from .plant import FMUPlant, Signal  # noqa: E402
from .cosim import (Block, ControllerBlock, NoiseBlock, PlantBlock, Recorder,  # noqa: E402
                    ReferenceBlock, run)
from .experiment import Estimation, run_experiment  # noqa: E402

__all__ = [
    "__version__", "PyidError",
    # scenarios and experiments (record -> identify -> redesign -> next record)
    "load_scenario", "Scenario", "run_experiment", "Estimation",
    # the method on arrays
    "identify", "Model", "Identification", "lq_design", "Controller", "discretise",
    "DiscreteController",
    # the plant and the loop: put your own Block in it
    "FMUPlant", "Signal", "Block", "run", "PlantBlock", "ReferenceBlock", "NoiseBlock",
    "ControllerBlock", "Recorder",
]
