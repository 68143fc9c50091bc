"""The compiled contact-geometry kernels (:mod:`jampin.contact_kernel`), imported on first use.

numba takes ~0.5 s to import; ``import jampin`` does not pay it, the first
contact computation that needs a kernel does. Later calls cost one global lookup.
"""

from __future__ import annotations

from types import ModuleType

_KERNEL: ModuleType | None = None


def kernel() -> ModuleType:
    """:mod:`jampin.contact_kernel`, imported on the first call."""
    global _KERNEL
    if _KERNEL is None:
        from . import contact_kernel

        _KERNEL = contact_kernel
    return _KERNEL
