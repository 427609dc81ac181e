"""RGBA arrays to PNG bytes through GDAL's PNG driver (no imaging library needed)."""
from __future__ import annotations

import warnings

import numpy as np


def png(rgba: np.ndarray) -> bytes:
    from rasterio.errors import NotGeoreferencedWarning
    from rasterio.io import MemoryFile

    rows, cols, bands = rgba.shape
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NotGeoreferencedWarning)  # a picture, not a map
        with MemoryFile() as mem:
            with mem.open(driver="PNG", width=cols, height=rows, count=bands, dtype="uint8") as dst:
                dst.write(np.moveaxis(rgba, -1, 0))
            return mem.read()


class ImageCache:
    """Encoded overhead images by (terrain record, size): a terrain's files never change, and
    encoding a 4 M-pixel PNG takes a second or more, so each is encoded once (the second of two
    simultaneous requests waits for the first rather than encoding it again)."""

    def __init__(self, size: int = 8):
        import threading
        from collections import OrderedDict

        self.size = size
        self._items: OrderedDict = OrderedDict()
        self._locks: dict = {}
        self._lock = threading.Lock()

    def get(self, key, make) -> bytes:
        import threading

        with self._lock:
            if key in self._items:
                self._items.move_to_end(key)
                return self._items[key]
            lock = self._locks.setdefault(key, threading.Lock())
        with lock:
            with self._lock:
                if key in self._items:
                    return self._items[key]
            data = make()
            with self._lock:
                self._items[key] = data
                self._locks.pop(key, None)
                while len(self._items) > self.size:
                    self._items.popitem(last=False)
            return data
