"""Importing the open3d wheel where the system has no libusb: open3d links libusb-1.0 at
import time, and the ``libusb-package`` wheel (PyPI) ships that library. It is loaded first
(globally, so the dynamic linker resolves open3d's dependency to it) when installed."""

from __future__ import annotations

import ctypes
from types import ModuleType


def import_open3d() -> ModuleType:
    """``import open3d``, with libusb from ``libusb-package`` loaded first when present.
    Raises ImportError when open3d cannot be imported."""
    try:
        import libusb_package  # type: ignore[import-not-found, import-untyped]
    except ImportError:
        pass
    else:
        path = libusb_package.get_library_path()
        if path is not None:
            ctypes.CDLL(str(path), mode=ctypes.RTLD_GLOBAL)
    import open3d  # type: ignore[import-not-found, import-untyped]

    return open3d
