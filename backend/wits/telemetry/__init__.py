"""Telemetry of executed drives (docs/telemetry.md): the :class:`Telemetry` columns, their readers
(CSV, JSON lines, ROS 2 bags) and writers. A numeric package: it never imports plans, storage or HTTP.

Examples
--------
>>> from wits.telemetry import read, to_csv
>>> tel = read(b"t_s,x,y,heading_deg\\n0,0,0,90\\n1,0.5,0,90\\n", "csv")
>>> tel.distance_m, to_csv(tel).splitlines()[0]
(0.5, 't_s,x,y,heading_deg')
"""
from __future__ import annotations

from ..errors import InputError
from .columns import COLUMNS, MAX_ROWS, OPTIONAL, REQUIRED, UNITS, WHEELS, Telemetry, from_columns
from .text import MAX_BYTES, read_csv, read_jsonl, to_csv, to_jsonl

FORMATS = ("csv", "jsonl", "rosbag2")
# How a file's format is told when not named: its media type, else its name's ending.
MEDIA_TYPES = {"text/csv": "csv", "application/x-ndjson": "jsonl", "application/jsonl": "jsonl",
               "application/jsonlines": "jsonl", "application/octet-stream": "rosbag2"}
SUFFIXES = {".csv": "csv", ".jsonl": "jsonl", ".ndjson": "jsonl", ".db3": "rosbag2", ".mcap": "rosbag2"}


def format_of(filename: str | None, media_type: str | None) -> str:
    """The format of a file from its name's ending, else its media type (:data:`SUFFIXES`, :data:`MEDIA_TYPES`).

    Examples
    --------
    >>> format_of("drive.ndjson", None), format_of(None, "text/csv; charset=utf-8"), format_of("x.db3", "text/csv")
    ('jsonl', 'csv', 'rosbag2')
    """
    for suffix, fmt in SUFFIXES.items():
        if filename and filename.lower().endswith(suffix):
            return fmt
    media = (media_type or "").split(";")[0].strip().lower()
    if media in MEDIA_TYPES:
        return MEDIA_TYPES[media]
    raise InputError(f"cannot tell the telemetry format of {filename or 'the body'!r} ({media or 'no media type'}): "
                     f"name it (format: {', '.join(FORMATS)}), or send it as text/csv, application/x-ndjson or "
                     "application/octet-stream (a bag), or as a file ending in .csv, .jsonl, .db3 or .mcap",
                     field="format")


def read(data: bytes, fmt: str, *, odometry_topic: str | None = None, joint_topic: str | None = None,
         joint_map=None, max_bytes: int = MAX_BYTES, max_rows: int = MAX_ROWS) -> Telemetry:
    """Telemetry from the bytes of a file of format ``fmt`` (one of :data:`FORMATS`); the bag options
    (topics, joint map) are refused for the text formats, which have nothing to map."""
    if fmt not in FORMATS:
        raise InputError(f"unknown format {fmt!r}; one of {', '.join(FORMATS)}", field="format")
    if fmt != "rosbag2":
        for name, value in (("odometry_topic", odometry_topic), ("joint_topic", joint_topic), ("joint_map", joint_map)):
            if value is not None:
                raise InputError(f"{name} applies to ROS 2 bags only, not to {fmt}", field=name)
        return (read_csv if fmt == "csv" else read_jsonl)(data, max_bytes=max_bytes, max_rows=max_rows)
    from .bags import JOINT_TOPIC, ODOMETRY_TOPIC, read_bag

    return read_bag(data, odometry_topic=odometry_topic or ODOMETRY_TOPIC,
                    joint_topic=JOINT_TOPIC if joint_topic is None else joint_topic, joint_map=joint_map,
                    max_bytes=max_bytes, max_rows=max_rows)


__all__ = ["COLUMNS", "FORMATS", "MAX_BYTES", "MAX_ROWS", "OPTIONAL", "REQUIRED", "UNITS", "WHEELS", "Telemetry",
           "format_of", "from_columns", "read", "read_csv", "read_jsonl", "to_csv", "to_jsonl"]
