"""The simulation's sample columns as an Apache Arrow IPC stream (docs/design.md §8.4, "binary columns").

Asked for with ``Accept: application/vnd.apache.arrow.stream`` on ``GET /api/plans/{id}/simulation``,
``GET /api/plans/{id}/state`` and ``POST /api/simulate``; JSON stays the default. One record batch
holds the columns of :class:`~wits.plans.simulation.SimulationSamples`, typed from that model:
``float64`` (null where the JSON has null), ``int32`` for the integer columns, a dictionary of strings
for ``hazard_class`` and a ``fixed_size_list<float64>[6]`` for ``wheel_z``. The rest of the answer is
the JSON document itself, in the schema's metadata under ``wits:document``, with the samples left out
(null) at the place ``wits:samples`` names (``samples``, or ``simulation.samples`` for a plan state).
Decoded, it is exactly the JSON answer.
"""
from __future__ import annotations

import typing

from pydantic_core import from_json, to_json

from .simulation import SimulationSamples

MEDIA_TYPE = "application/vnd.apache.arrow.stream"
DOCUMENT_KEY, SAMPLES_KEY = b"wits:document", b"wits:samples"


def _kind(annotation) -> str:
    if annotation == list[float] or typing.get_args(annotation) and typing.get_args(annotation)[0] == float | None:
        return "float"
    if annotation == list[int]:
        return "int"
    inner = typing.get_args(annotation)[0]
    return "wheels" if typing.get_origin(inner) is list else "class"


# Column name -> "float", "int", "class" or "wheels", from the model (one place says what a column is).
KINDS = {name: _kind(field.annotation) for name, field in SimulationSamples.model_fields.items()}


def _arrow_type(kind: str):
    import pyarrow as pa

    return {"float": pa.float64(), "int": pa.int32(), "class": pa.dictionary(pa.int8(), pa.string()),
            "wheels": pa.list_(pa.float64(), 6)}[kind]


def columns_to_arrow(columns: dict | None, document: dict, path: tuple[str, ...] = ("samples",)) -> bytes:
    """The Arrow IPC stream of numpy sample ``columns`` (NaN and infinities become nulls, as the JSON's
    None) and the rest of the ``document`` (its samples null at ``path``); :func:`from_arrow` of it
    equals the JSON document of the same values, without going through JSON.

    Examples
    --------
    >>> import numpy as np
    >>> cols = {"s": np.array([0.0, 0.5]), "z": np.array([1.0, np.nan]), "flags": np.array([0, 4]),
    ...         "hazard_class": np.array(["safe", "risky"]), "wheel_z": np.zeros((2, 6))}
    >>> doc = from_arrow(columns_to_arrow(cols, {"revision": 3, "samples": None}))
    >>> doc["samples"]["z"], doc["samples"]["flags"], doc["samples"]["wheel_z"][1][:2]
    ([1.0, None], [0, 4], [0.0, 0.0])
    """
    import numpy as np
    import pyarrow as pa

    arrays = {}
    for name, a in (columns or {}).items():
        kind = KINDS.get(name, "float")
        if kind == "class":
            arrays[name] = pa.array(np.asarray(a, dtype=str)).dictionary_encode().cast(_arrow_type(kind))
        elif kind == "int":
            arrays[name] = pa.array(np.asarray(a, dtype=np.int32))
        elif kind == "wheels":
            flat = np.ascontiguousarray(a, dtype=np.float64).ravel()
            arrays[name] = pa.FixedSizeListArray.from_arrays(pa.array(flat, mask=~np.isfinite(flat)), 6)
        else:
            values = np.asarray(a, dtype=np.float64)
            arrays[name] = pa.array(values, mask=~np.isfinite(values))
    return _stream(arrays if columns is not None else None, document, path)


def rewrap(stream: bytes, document: dict, path: tuple[str, ...]) -> bytes:
    """The columns of an Arrow ``stream`` of ours under another document (e.g. a simulation's columns in
    its plan's state): the record batch is reused as it is, only the metadata is new."""
    _old, old_path, table = read_arrow(stream)
    return _stream({name: table.column(name).combine_chunks() for name in table.column_names} if old_path else None,
                   document, path)


def _stream(arrays: dict | None, document: dict, path: tuple[str, ...]) -> bytes:
    import pyarrow as pa

    metadata = {DOCUMENT_KEY: to_json(document, inf_nan_mode="null"),
                SAMPLES_KEY: ".".join(path).encode() if arrays is not None else b""}
    fields = [pa.field(name, array.type) for name, array in (arrays or {}).items()]
    schema = pa.schema(fields, metadata=metadata)
    sink = pa.BufferOutputStream()
    with pa.ipc.new_stream(sink, schema) as writer:
        if fields:
            writer.write_batch(pa.record_batch(list(arrays.values()), schema=schema))
    return sink.getvalue().to_pybytes()


def read_arrow(data: bytes):
    """``(document, path, table)``: the document without its samples, where they go, and the Arrow table."""
    import pyarrow as pa

    reader = pa.ipc.open_stream(data)
    table = reader.read_all()
    metadata = reader.schema.metadata or {}
    if DOCUMENT_KEY not in metadata:
        raise ValueError("not a wits Arrow stream: no wits:document in its metadata")
    path = tuple(p for p in metadata.get(SAMPLES_KEY, b"").decode().split(".") if p)
    return from_json(metadata[DOCUMENT_KEY]), path, table


def from_arrow(data: bytes) -> dict:
    """The JSON document of an Arrow stream made by :func:`columns_to_arrow`, samples back as lists."""
    document, path, table = read_arrow(data)
    if not path:
        return document
    samples = {name: table.column(name).to_pylist() for name in table.column_names}
    return _put(document, path, samples)


def _put(document: dict, path: tuple[str, ...], samples) -> dict:
    head, *rest = path
    return {**document, head: samples if not rest else _put(document[head], tuple(rest), samples)}
