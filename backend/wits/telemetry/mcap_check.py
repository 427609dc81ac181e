"""An MCAP file's chunks checked before rosbags opens it: rosbags inflates each chunk whole, and a
few kilobytes of zstd can claim gigabytes (a decompression bomb). Every chunk must use a compression
rosbags knows, declare at most :data:`MAX_CHUNK_BYTES`, all together at most :data:`MAX_EXPANDED_BYTES`,
and inflate to no more than it declares (checked by inflating it with that bound).

MCAP records (https://mcap.dev/spec): an opcode byte, a little-endian uint64 length, the content; a
chunk's content starts with start and end times (uint64), ``uncompressed_size`` (uint64), a CRC
(uint32), the compression as a uint32-length string, then its records as a uint64-length blob.
"""
from __future__ import annotations

import struct

from ..errors import InputError

MAX_CHUNK_BYTES = 64 * 1024 * 1024
MAX_EXPANDED_BYTES = 512 * 1024 * 1024
CHUNK, FOOTER = 0x06, 0x02
_MAGIC_LENGTH = 8


def _refuse(why: str) -> InputError:
    return InputError(f"the MCAP bag cannot be read safely: {why}", field="file")


def _inflated_size(data: bytes, compression: str, bound: int) -> int:
    """The inflated size of a chunk's records, inflating at most ``bound + 1`` bytes."""
    if compression == "":
        return len(data)
    try:
        if compression == "zstd":
            try:
                from compression import zstd  # Python 3.14
            except ImportError:
                from backports import zstd
            out = zstd.ZstdDecompressor().decompress(data, max_length=bound + 1)
        else:
            from lz4.frame import LZ4FrameDecompressor

            out = LZ4FrameDecompressor().decompress(data, max_length=bound + 1)
    except Exception as exc:  # a damaged stream is refused here as it would be by the reader
        raise _refuse(f"a {compression} chunk does not inflate ({type(exc).__name__})") from None
    return len(out)


def check_mcap(data: bytes) -> None:
    """Raise :class:`~wits.InputError` (field ``file``) unless every chunk of ``data`` is within bounds.

    Examples
    --------
    >>> check_mcap(b"\\x89MCAP0\\r\\n" + bytes([6]) + struct.pack("<Q", 10**12))
    Traceback (most recent call last):
    ...
    wits.errors.InputError: file: the MCAP bag cannot be read safely: a record runs past the end of the file (at byte 8)
    """
    view = memoryview(data)
    pos, total = _MAGIC_LENGTH, 0
    while pos + 9 <= len(view):
        opcode = view[pos]
        (length,) = struct.unpack_from("<Q", view, pos + 1)
        start, end = pos + 9, pos + 9 + length
        if end > len(view):
            raise _refuse(f"a record runs past the end of the file (at byte {pos})")
        if opcode == CHUNK:
            if length < 32:
                raise _refuse(f"a chunk record is too short (at byte {pos})")
            (declared,) = struct.unpack_from("<Q", view, start + 16)
            (name_length,) = struct.unpack_from("<I", view, start + 28)
            at = start + 32 + name_length
            if at + 8 > end:
                raise _refuse(f"a chunk record is cut short (at byte {pos})")
            compression = bytes(view[start + 32:at]).decode("utf-8", "replace")
            (records_length,) = struct.unpack_from("<Q", view, at)
            if compression not in ("", "zstd", "lz4"):
                raise _refuse(f"unknown chunk compression {compression[:20]!r}")
            if at + 8 + records_length > end:
                raise _refuse(f"a chunk's records run past the chunk (at byte {pos})")
            if declared > MAX_CHUNK_BYTES:
                raise _refuse(f"a chunk inflates to {declared:,} bytes, over {MAX_CHUNK_BYTES:,}")
            total += declared
            if total > MAX_EXPANDED_BYTES:
                raise _refuse(f"its chunks inflate to over {MAX_EXPANDED_BYTES:,} bytes")
            if _inflated_size(bytes(view[at + 8:at + 8 + records_length]), compression, declared) > declared:
                raise _refuse(f"a chunk inflates to more than the {declared:,} bytes it declares")
        elif opcode == FOOTER:
            return
        pos = end
