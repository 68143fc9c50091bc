"""The compiled contact-geometry kernels, imported on first use.

:mod:`jampin.geometry.contact_kernel` (contact features, face patches, merging in a plane) and
:mod:`jampin.geometry.clearance_kernel` (the undeclared-pair broad phase), and
:mod:`jampin.geometry.stacked_kernel` (both over a stack of configurations) are numba
modules; numba takes ~0.5 s to import, so ``import jampin`` does not load them:
the first computation that needs one does. Later calls cost a dictionary lookup.
"""

from __future__ import annotations

import importlib
from types import ModuleType

_LOADED: dict[str, ModuleType] = {}


def _load(name: str) -> ModuleType:
    module = _LOADED.get(name)
    if module is None:
        module = _LOADED[name] = importlib.import_module(f"jampin.geometry.{name}")
    return module


def contact_kernel() -> ModuleType:
    """:mod:`jampin.geometry.contact_kernel`, imported on the first call."""
    return _load("contact_kernel")


def clearance_kernel() -> ModuleType:
    """:mod:`jampin.geometry.clearance_kernel`, imported on the first call."""
    return _load("clearance_kernel")


def stacked_kernel() -> ModuleType:
    """:mod:`jampin.geometry.stacked_kernel`, imported on the first call."""
    return _load("stacked_kernel")
