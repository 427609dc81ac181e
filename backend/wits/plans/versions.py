"""The content version of a terrain record (docs/tiles.md ``version``), a pure function of its row."""
from __future__ import annotations

from ..terrain.prepare import content_version


def record_version(kind: str, params: dict, dem_file: str | None, ortho_file: str | None) -> str:
    """16 hex digits from what the terrain's files are.

    Synthetic: its generator parameters. Upload or copied file: the stored files' content-derived
    names. File referenced in place: the sources' fingerprints (path, size, mtime, etag).

    Examples
    --------
    >>> record_version("synthetic", {"seed": 1, "size_m": 100.0, "cell_size": 0.1}, None, None) == \\
    ...     record_version("synthetic", {"seed": 1, "size_m": 100.0, "cell_size": 0.1}, None, None)
    True
    """
    if kind == "synthetic":
        parts = {k: params.get(k) for k in ("seed", "size_m", "cell_size")}
    elif dem_file:
        parts = {"dem": dem_file, "ortho": ortho_file}
    else:
        sources = params.get("sources") or {}
        parts = {key: (sources.get(key) or {}).get("fingerprint") for key in ("dem", "ortho")}
    return content_version({"kind": "synthetic" if kind == "synthetic" else "files", **parts})
