"""Service settings from the environment (WITS_*); secure defaults."""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from .errors import InputError


@dataclass(frozen=True)
class Settings:
    data_dir: Path
    database_url: str
    host: str = "127.0.0.1"          # loopback unless configured otherwise
    port: int = 8000
    bootstrap_token: str | None = None
    max_upload_mb: int = 2048
    frontend_dir: Path | None = None  # the built web app (frontend/dist); None: API only
    login_window_s: float = 60.0      # failed logins count against the rate limit this long
    terrain_roots: str | None = None  # WITS_TERRAIN_ROOTS: where registration may read (default data_dir/import)
    tile_store: str | None = None     # WITS_TILE_STORE: s3://bucket[/prefix] for prepared tiles and uploads; None: local
    max_json_kb: int = 8192           # WITS_MAX_JSON_KB: a JSON body's cap (auth routes: 16 KiB; api/limits.py)
    header_timeout_s: float = 10.0    # WITS_HEADER_TIMEOUT_S: request line and headers within this (api/protocol.py)
    body_timeout_s: float = 30.0      # WITS_BODY_TIMEOUT_S: a JSON body whole, an upload's every chunk, within this
    trusted_proxies: tuple[str, ...] = ()  # WITS_TRUSTED_PROXIES: whose X-Forwarded-For counts (api/forwarded.py)
    demo_plan: bool = True            # WITS_DEMO_PLAN: a first start makes the demo plan on a synthetic terrain

    @classmethod
    def from_env(cls, env=None) -> "Settings":
        env = os.environ if env is None else env
        data_dir = Path(env.get("WITS_DATA_DIR", "data")).resolve()
        url = env.get("WITS_DATABASE_URL") or f"sqlite:///{data_dir / 'wits.db'}"
        try:
            port = int(env.get("WITS_PORT", "8000"))
            max_mb = int(env.get("WITS_MAX_UPLOAD_MB", "2048"))
        except ValueError:
            raise InputError("WITS_PORT and WITS_MAX_UPLOAD_MB must be integers", field="WITS_PORT") from None
        try:
            window = float(env.get("WITS_LOGIN_WINDOW_S", "60"))
        except ValueError:
            window = float("nan")
        if not 0 < window < 86400:
            raise InputError("WITS_LOGIN_WINDOW_S must be a number of seconds in (0, 86400)",
                             field="WITS_LOGIN_WINDOW_S")
        hostile = _hostile_input(env)
        demo = env.get("WITS_DEMO_PLAN", "").strip() or "1"  # empty: the default, as for the others
        if demo not in ("0", "1"):
            raise InputError("WITS_DEMO_PLAN must be 1 (a first start makes the demo plan) or 0 (it does not)",
                             field="WITS_DEMO_PLAN")
        from .terrain.tilestore import parse as parse_store  # refuses anything but s3://bucket[/prefix]

        store = parse_store(env.get("WITS_TILE_STORE"))
        frontend = env.get("WITS_FRONTEND_DIR") or (Path(__file__).resolve().parents[2] / "frontend" / "dist")
        return cls(data_dir=data_dir, database_url=url, host=env.get("WITS_HOST", "127.0.0.1"), port=port,
                   bootstrap_token=env.get("WITS_BOOTSTRAP_TOKEN") or None, max_upload_mb=max_mb,
                   frontend_dir=Path(frontend), login_window_s=window,
                   terrain_roots=env.get("WITS_TERRAIN_ROOTS") or None, tile_store=store.url if store else None,
                   demo_plan=demo == "1", **hostile)


def _hostile_input(env) -> dict:
    """The bounds on what a client may send: body caps, deadlines, the proxies whose headers count."""
    bounds = {"WITS_MAX_JSON_KB": ("max_json_kb", int, 1, 2**21), "WITS_HEADER_TIMEOUT_S": ("header_timeout_s", float, 0.1, 3600),
              "WITS_BODY_TIMEOUT_S": ("body_timeout_s", float, 0.1, 3600)}
    found = {}
    for name, (key, kind, low, high) in bounds.items():
        if name in env and env[name].strip():
            try:
                value = kind(env[name])
            except ValueError:
                value = None
            if value is None or not low <= value <= high:
                raise InputError(f"{name} must be a number in [{low}, {high}]", field=name)
            found[key] = value
    proxies = tuple(p.strip() for p in env.get("WITS_TRUSTED_PROXIES", "").split(",") if p.strip())
    if "*" in proxies:
        raise InputError("WITS_TRUSTED_PROXIES names the proxies' addresses or networks; '*' would trust anyone",
                         field="WITS_TRUSTED_PROXIES")
    found["trusted_proxies"] = proxies
    return found
