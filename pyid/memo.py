"""Small bounded caches of exact numerical results (the same arrays, bit for bit).

The redesign search designs and discretises one controller per observer root for the same model
and weights, and an identification iteration asks for the roots of the same denominator several
times; the results that repeat are remembered here, keyed by the exact coefficients
(``ndarray.tobytes()``), the oldest entry dropped when a cache is full.
"""
from __future__ import annotations

__all__ = ["remember"]


def remember(cache: dict, key, make, size: int):
    """``cache[key]``, made by ``make()`` on a miss; at ``size`` entries the oldest goes."""
    hit = cache.get(key)
    if hit is None:
        hit = make()
        if len(cache) >= size:
            cache.pop(next(iter(cache)))
        cache[key] = hit
    return hit
