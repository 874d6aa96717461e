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
# the public names, imported when first used (PEP 562): ``import pyid`` and ``python -m pyid``
# stay light until the toolchain is needed, so the CLI can turn a Ctrl-C during the imports
# into one line and exit code 130
_API = {"load_scenario": "scenario", "Scenario": "scenario", "identify": "yk", "Model": "yk",
        "Identification": "yk", "lq_design": "design", "Controller": "design",
        "discretise": "controller", "DiscreteController": "controller", "FMUPlant": "plant",
        "Signal": "plant", "FmuWarning": "fmu_log", "PlantStarter": "operating_point", "Block": "cosim", "ControllerBlock": "cosim", "NoiseBlock": "cosim",
        "PlantBlock": "cosim", "Recorder": "cosim", "ReferenceBlock": "cosim", "run": "cosim",
        "Estimation": "experiment", "run_experiment": "experiment", "nominal_model": "experiment"}


def __getattr__(name):
    module = _API.get(name)
    if module is None:
        raise AttributeError(f"module 'pyid' has no attribute {name!r}")
    import importlib
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_API))


__all__ = [
    "__version__", "PyidError",
    # scenarios and experiments (record -> identify -> redesign -> next record)
    "load_scenario", "Scenario", "run_experiment", "Estimation", "nominal_model",
    # the method on arrays
    "identify", "Model", "Identification", "lq_design", "Controller", "discretise",
    "DiscreteController",
    # the plant and the loop: put your own Block in it
    "FMUPlant", "Signal", "FmuWarning", "PlantStarter", "Block", "run", "PlantBlock", "ReferenceBlock", "NoiseBlock",
    "ControllerBlock", "Recorder",
]
