"""Telemetry as bytes to keep: an Arrow IPC stream of its present columns (float64, zstd-compressed
buffers), read back into a validated :class:`~wits.telemetry.Telemetry`."""
from __future__ import annotations

import numpy as np

from .columns import Telemetry


def to_ipc(telemetry: Telemetry) -> bytes:
    """The present columns as one record batch of an Arrow IPC stream.

    Examples
    --------
    >>> tel = Telemetry.from_columns({"t_s": [0, 1], "x": [0, 1], "y": [0, 0], "heading_deg": [90, 90]})
    >>> from_ipc(to_ipc(tel))["x"].tolist()
    [0.0, 1.0]
    """
    import pyarrow as pa

    columns = telemetry.columns(only_present=True)
    batch = pa.record_batch([pa.array(a) for a in columns.values()], names=list(columns))
    sink = pa.BufferOutputStream()
    with pa.ipc.new_stream(sink, batch.schema, options=pa.ipc.IpcWriteOptions(compression="zstd")) as writer:
        writer.write_batch(batch)
    return sink.getvalue().to_pybytes()


def from_ipc(data: bytes) -> Telemetry:
    """The telemetry of :func:`to_ipc` (checked again on the way in, like any columns)."""
    import pyarrow as pa

    table = pa.ipc.open_stream(data).read_all()
    return Telemetry.from_columns({name: np.asarray(table.column(name).to_numpy(), dtype=np.float64)
                                   for name in table.column_names})
