"""Reliability tests: damaged and swapped cache files, and reruns after ``kill -9``.

The control fixtures (a hand-built outcome table, not simulations) and this folder's helpers are
made importable by name, here and in the worker processes the tests spawn."""
import os
import sys

_HERE = os.path.dirname(os.path.abspath(__file__))
for _d in (_HERE, os.path.join(os.path.dirname(_HERE), "control")):
    if _d not in sys.path:
        sys.path.insert(0, _d)
