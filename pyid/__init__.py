"""pyid: closed-loop identification and LQ control design on FMU plants.

The modified dual Youla-Kucera scheme (docs/method.md) run on a Co-Simulation FMU in a
step-synchronous loop with a discrete LQ controller.
"""
__version__ = "0.2.0"

from .errors import PyidError  # noqa: E402

__all__ = ["__version__", "PyidError"]
