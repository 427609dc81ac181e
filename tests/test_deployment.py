"""The docker-compose deployment, checked without Docker: its structure, its secrets, and that the proxy
config, the image and the app agree on ports, paths and limits.

Compose's variable interpolation (``${VAR}``, ``${VAR:-default}``, ``${VAR:?message}``, ``$$``) is
re-implemented here for the forms the file uses, so the checks see what compose would run.
"""
import re
from pathlib import Path

import pytest
import yaml

from wits.api.routers import auth, events, health, tiles

ROOT = Path(__file__).resolve().parents[1]
TEMPLATE = ROOT / "deploy" / "nginx" / "wits.conf.template"
VARIABLE = re.compile(r"\$\$|\$\{(\w+)(?:(:-|:\?)([^}]*))?\}")


def interpolate(value, env):
    if isinstance(value, dict):
        return {k: interpolate(v, env) for k, v in value.items()}
    if isinstance(value, list):
        return [interpolate(v, env) for v in value]
    if not isinstance(value, str):
        return value

    def one(match):
        if match.group(0) == "$$":
            return "$"
        name, op, arg = match.groups()
        if env.get(name):
            return env[name]
        if op == ":?":
            raise KeyError(f"{name}: {arg}")
        return arg if op == ":-" else ""
    return VARIABLE.sub(one, value)


def env_example():
    lines = (ROOT / "deploy" / ".env.example").read_text().splitlines()
    return dict(line.split("=", 1) for line in lines if line and not line.startswith("#"))


def compose(env):
    return interpolate(yaml.safe_load((ROOT / "docker-compose.yml").read_text()), env)


@pytest.fixture(scope="module")
def spec():
    return compose({**env_example(), "POSTGRES_PASSWORD": "s3cret-Pw"})


def test_services_volumes_and_health(spec):
    services = spec["services"]
    assert set(services) == {"postgres", "wits", "worker", "proxy", "minio", "minio-setup"}
    pg, app, proxy = services["postgres"], services["wits"], services["proxy"]
    assert re.fullmatch(r"postgres:1[67](\.\d+)?(-\w+)?", pg["image"])
    assert "pg-data:/var/lib/postgresql/data" in pg["volumes"]
    assert "wits-data:/data" in app["volumes"]
    assert set(spec["volumes"]) == {"pg-data", "wits-data", "minio-data", "proxy-cache"}
    assert "proxy-cache:/var/cache/nginx/wits-tiles" in proxy["volumes"]
    for name, service in services.items():
        assert service["healthcheck"]["test"], name
        assert service.get("restart") == ("no" if name == "minio-setup" else "unless-stopped"), name
    assert app["depends_on"] == {"postgres": {"condition": "service_healthy"}}
    assert proxy["depends_on"] == {"wits": {"condition": "service_healthy"}}
    assert "pg_isready" in pg["healthcheck"]["test"][1]
    assert any(health.router.routes[0].path in part for part in app["healthcheck"]["test"])


def test_jobs_run_on_scalable_workers_of_the_same_image_and_database(spec):
    app, worker = spec["services"]["wits"], spec["services"]["worker"]
    assert worker["image"] == app["image"] and worker["command"] == ["wits", "worker"]
    assert "container_name" not in worker and "ports" not in worker and worker["deploy"]["replicas"] >= 1
    assert worker["environment"]["WITS_DATABASE_URL"] == app["environment"]["WITS_DATABASE_URL"]
    assert "wits-data:/data" in worker["volumes"]
    # The web replicas leave the jobs to the workers.
    assert app["environment"]["WITS_JOB_RUNNER"] == "0" and "WITS_JOB_RUNNER" not in worker["environment"]


def test_wits_runs_as_scalable_replicas_behind_the_proxy_only(spec):
    app = spec["services"]["wits"]
    assert app["build"] == "." and app["deploy"]["replicas"] >= 2
    # A fixed name or a published port would stop `docker compose up --scale wits=3`.
    assert "container_name" not in app and "ports" not in app
    assert [name for name, s in spec["services"].items() if "ports" in s] == ["proxy"]
    env = app["environment"]
    assert env["WITS_HOST"] == "0.0.0.0" and env["WITS_DATA_DIR"] == "/data"
    assert env["WITS_DATABASE_URL"] == "postgresql+psycopg://wits:s3cret-Pw@postgres:5432/wits"
    # X-Forwarded-For from the proxy service only (never FORWARDED_ALLOW_IPS=*: the client writes it).
    assert env["WITS_TRUSTED_PROXIES"] == "proxy" and "FORWARDED_ALLOW_IPS" not in env


def test_the_proxy_listens_on_loopback_unless_told_otherwise(spec):
    assert spec["services"]["proxy"]["ports"] == ["127.0.0.1:8080:80"]
    opened = compose({"POSTGRES_PASSWORD": "x", "WITS_BIND": "0.0.0.0", "WITS_PUBLIC_PORT": "80"})
    assert opened["services"]["proxy"]["ports"] == ["0.0.0.0:80:80"]
    assert compose({"POSTGRES_PASSWORD": "x"})["services"]["proxy"]["ports"] == ["127.0.0.1:8080:80"]


def test_secrets_come_only_from_the_environment():
    example = env_example()
    assert example["POSTGRES_PASSWORD"] == "" and example["WITS_BOOTSTRAP_TOKEN"] == ""
    with pytest.raises(KeyError, match="POSTGRES_PASSWORD"):
        compose(example)  # compose refuses to start without a password
    text = (ROOT / "docker-compose.yml").read_text()
    for secret in ("POSTGRES_PASSWORD", "WITS_BOOTSTRAP_TOKEN"):
        for line in text.splitlines():
            if re.match(rf"\s*{secret}:", line):
                assert "${" + secret in line, line
    # Every variable the file reads is documented in the example.
    assert {m.group(1) for m in VARIABLE.finditer(text) if m.group(1)} <= set(example)
    ignored = (ROOT / ".dockerignore").read_text().split()
    assert {".env", ".venv", "**/node_modules", ".git"} <= set(ignored)


def test_the_proxy_config_matches_the_app(spec):
    proxy = spec["services"]["proxy"]
    assert re.fullmatch(r"nginx:1\.(2[89]|[3-9]\d)(\.\d+)?-alpine", proxy["image"])  # `resolve` needs >= 1.27.3
    source, target, mode = proxy["volumes"][0].split(":")
    assert (ROOT / source).resolve() == TEMPLATE and target == "/etc/nginx/templates/default.conf.template"
    conf = TEMPLATE.read_text()
    port = spec["services"]["wits"]["environment"]["WITS_PORT"]
    assert re.search(rf"server wits:{port} resolve;", conf)
    # nginx must drop idle upstream connections before the app does, or a request can race the close.
    upstream_idle = int(re.search(r"keepalive_timeout (\d+)s;", conf).group(1))
    app_idle = int(re.search(r"timeout_keep_alive=(\d+)", (ROOT / "backend/wits/cli.py").read_text()).group(1))
    assert upstream_idle < app_idle
    assert "client_max_body_size ${WITS_MAX_UPLOAD_MB}m;" in conf
    assert proxy["environment"]["WITS_MAX_UPLOAD_MB"] == spec["services"]["wits"]["environment"]["WITS_MAX_UPLOAD_MB"]
    # The WebSocket location covers the app's event route and nothing else of the API.
    pattern = re.search(r"location ~ (\S+) \{([^}]*)\}", conf)
    socket_path = next(r.path for r in events.router.routes if r.path.endswith("/events"))
    assert re.search(pattern.group(1), socket_path.replace("{plan_id}", "42"))
    assert not re.search(pattern.group(1), "/api/plans/42/hazards")
    assert "proxy_set_header Upgrade $http_upgrade;" in pattern.group(2)
    assert "proxy_set_header Connection $connection_upgrade;" in pattern.group(2)
    # nginx drops server-level proxy_set_header in a location that sets its own: each sets them all.
    for block in re.findall(r"location [^@{]*\{([^}]*)\}", conf):
        for header in ("Host $http_host", "X-Forwarded-For $remote_addr", "X-Forwarded-Proto $scheme", "X-Real-IP"):
            assert f"proxy_set_header {header}" in block
    assert "$proxy_add_x_forwarded_for" not in conf  # it keeps what the client sent


def test_the_tile_cache_covers_the_tiles_and_asks_the_app_who_calls(spec):
    conf = TEMPLATE.read_text()
    blocks = dict(re.findall(r"location (~ \S+|= \S+) \{([^}]*)\}", conf))
    cached = [(where, block) for where, block in blocks.items() if "proxy_cache wits_tiles;" in block]
    assert len(cached) == 1
    where, block = cached[0]
    pattern = where.removeprefix("~ ")
    # Every route under the pattern is a versioned (immutable) answer of the tiles router, and only those.
    versioned = [r.path for r in tiles.router.routes if "/v/{version}/" in r.path]
    assert len(versioned) == 3
    for path in versioned:
        assert re.search(pattern, path.replace("{terrain_id}", "3").replace("{version}", "0123456789abcdef"))
    for other in ("/api/terrains/3", "/api/terrains/3/height", "/api/terrains/register", "/api/terrains/3/v"):
        assert not re.search(pattern, other)
    assert "private, max-age=31536000, immutable" == tiles.IMMUTABLE
    assert "proxy_ignore_headers Cache-Control Expires;" in block  # the app says private; Set-Cookie is obeyed
    assert "proxy_cache_key $request_uri;" in block  # no credentials in the key: one copy for all
    assert re.search(r"proxy_cache_valid 200 \d+d;", block) and "proxy_cache_valid any" not in block
    assert "add_header X-Cache-Status $upstream_cache_status always;" in block
    assert "error_page 401 = @unauthenticated;" in block and "@unavailable" in block
    # proxy_cache_path: bounded, in the directory the compose volume is mounted on.
    assert re.search(r"proxy_cache_path /var/cache/nginx/wits-tiles .*keys_zone=wits_tiles:\S+ max_size=\d+g", conf)
    assert conf.count("proxy_cache wits_tiles;") == 1
    # Each cached answer is first authenticated by the app: a GET route that needs a current user.
    sub = re.search(r"auth_request (\S+);", block).group(1)
    auth_block = blocks[f"= {sub}"]
    assert "internal;" in auth_block and "proxy_method GET;" in auth_block
    target = re.search(r"proxy_pass http://wits(\S+);", auth_block).group(1)
    route = next(r for r in auth.router.routes if r.path == target)
    assert route.methods == {"GET"} and "user" in route.endpoint.__code__.co_varnames
    # Its answer is not cached (a revoked token is refused at once), nor the credentials stored.
    assert "proxy_cache off;" in auth_block
    assert "proxy_set_header Authorization" not in auth_block and "proxy_set_header Cookie" not in auth_block


def test_the_image_builds_the_app_and_serves_it():
    dockerfile = (ROOT / "Dockerfile").read_text()
    stages = re.findall(r"^FROM (\S+) AS (\w+)", dockerfile, re.M)
    assert [s[0].split(":")[0] for s in stages] == ["node", "python"] and stages[1][0] == "python:3.11-slim"
    assert "RUN npm ci" in dockerfile and "RUN npm run build" in dockerfile
    assert "requirements.lock" in dockerfile and "COPY --from=frontend" in dockerfile
    assert re.search(r"^USER wits$", dockerfile, re.M)
    assert re.search(r'^CMD \["wits", "serve"\]$', dockerfile, re.M)
    assert "WITS_FRONTEND_DIR=/app/frontend/dist" in dockerfile and "WITS_HOST=0.0.0.0" in dockerfile


def test_minio_is_optional_and_private(spec):
    services = spec["services"]
    # Only with `--profile s3`: a plain `docker compose up` runs no object store.
    assert [n for n, s in services.items() if "profiles" in s] == ["minio", "minio-setup"]
    assert all(services[n]["profiles"] == ["s3"] for n in ("minio", "minio-setup"))
    minio = services["minio"]
    assert re.fullmatch(r"minio/minio:RELEASE\.\d{4}-\d\d-\d\dT[\d-]+Z", minio["image"])  # pinned, not :latest
    assert "minio-data:/data" in minio["volumes"] and "ports" not in minio
    assert minio["healthcheck"]["test"] == ["CMD", "mc", "ready", "local"]
    assert services["minio-setup"]["depends_on"] == {"minio": {"condition": "service_healthy"}}
    # The replicas do not wait for MinIO: without the profile it does not exist.
    assert set(services["wits"]["depends_on"]) == {"postgres"}


def test_minio_credentials_come_from_env_and_are_required_by_its_entrypoint():
    text = (ROOT / "docker-compose.yml").read_text()
    for secret in ("MINIO_ROOT_PASSWORD", "MINIO_ROOT_USER", "AWS_SECRET_ACCESS_KEY", "AWS_ACCESS_KEY_ID"):
        lines = [line for line in text.splitlines() if re.match(rf"\s*{secret}:", line)]
        assert lines and all(line.split(":", 1)[1].strip() == "${" + secret + ":-}" for line in lines), lines
    example = env_example()
    for secret in ("MINIO_ROOT_PASSWORD", "MINIO_ROOT_USER", "AWS_SECRET_ACCESS_KEY", "AWS_ACCESS_KEY_ID"):
        assert example[secret] == ""
    # Compose interpolates disabled profiles too, so an empty login is refused at start instead:
    # MinIO itself would fall back to its published default login.
    script = compose({"POSTGRES_PASSWORD": "x"})["services"]["minio"]["command"][0]
    assert 'test "${#MINIO_ROOT_PASSWORD}" -ge 8' in script and "exit 1" in script
    assert script.index("exit 1") < script.index("exec minio server /data")


def test_replicas_get_the_object_store_settings_from_env():
    env = {"POSTGRES_PASSWORD": "x", "AWS_ENDPOINT_URL": "http://minio:9000", "AWS_ACCESS_KEY_ID": "wits",
           "AWS_SECRET_ACCESS_KEY": "k3y-k3y-k3y", "WITS_TERRAIN_ROOTS": "/data/import:s3://wits-terrain/hirise",
           "WITS_S3_BUCKET": "wits-terrain"}
    spec = compose(env)
    app = spec["services"]["wits"]["environment"]
    from wits.terrain.sources import gdal_env, roots_from_env

    opts = gdal_env(app)
    assert (opts["AWS_S3_ENDPOINT"], opts["AWS_HTTPS"], opts["AWS_VIRTUAL_HOSTING"]) == ("minio:9000", "NO", "FALSE")
    assert opts["session"].get_credential_options()["AWS_SECRET_ACCESS_KEY"] == "k3y-k3y-k3y"
    assert [str(r) for r in roots_from_env(app)] == ["/data/import", "s3://wits-terrain/hirise/"]
    assert spec["services"]["minio-setup"]["environment"]["WITS_S3_BUCKET"] == "wits-terrain"
    # Without them (the default .env) the replicas read local files only, under /data/import.
    plain = compose({**env_example(), "POSTGRES_PASSWORD": "x"})["services"]["wits"]["environment"]
    assert "session" not in gdal_env(plain) and "AWS_S3_ENDPOINT" not in gdal_env(plain)
    assert [str(r) for r in roots_from_env(plain)] == ["/data/import"]
