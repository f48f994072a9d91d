"""argparse types of the workspace tools: numbers that must be finite and positive.

``float`` takes ``nan``, ``inf`` and negatives; a ``--duration nan`` ran a graph for ever.
With these as ``type=``, argparse refuses such a value itself, in one line naming the
option (``argument --duration: expected seconds > 0, got nan``), exit code 2.
"""
import argparse
import math

__all__ = ['seconds', 'seconds_or_zero', 'positive']


def _finite(text, test, expected):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected {expected}, got {text!r}') from None
    if not (math.isfinite(value) and test(value)):
        raise argparse.ArgumentTypeError(f'expected {expected}, got {text}')
    return value


def seconds(text) -> float:
    """A duration or period: finite seconds > 0."""
    return _finite(text, lambda v: v > 0, 'seconds > 0')


def seconds_or_zero(text) -> float:
    """A delay, or a period where 0 means none: finite seconds >= 0."""
    return _finite(text, lambda v: v >= 0, 'seconds >= 0')


def positive(text) -> float:
    """A rate or factor: a finite number > 0."""
    return _finite(text, lambda v: v > 0, 'a finite number > 0')
