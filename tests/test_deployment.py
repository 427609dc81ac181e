"""The docker-compose deployment, checked without Docker: its structure, its secrets, and that the proxy
config, the image and the app agree on ports, paths and limits.

Compose's variable interpolation (``${VAR}``, ``${VAR:-default}``, ``${VAR:?message}``, ``$$``) is
re-implemented here for the forms the file uses, so the checks see what compose would run.
"""
import re
from pathlib import Path

import pytest
import yaml

from wits.api.routers import events, health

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
    assert set(services) == {"postgres", "wits", "proxy"}
    pg, app, proxy = services["postgres"], services["wits"], services["proxy"]
    assert re.fullmatch(r"postgres:1[67](\.\d+)?(-\w+)?", pg["image"])
    assert "pg-data:/var/lib/postgresql/data" in pg["volumes"]
    assert "wits-data:/data" in app["volumes"]
    assert set(spec["volumes"]) == {"pg-data", "wits-data"}
    for name, service in services.items():
        assert service["healthcheck"]["test"], name
        assert service.get("restart") == "unless-stopped", name
    assert app["depends_on"] == {"postgres": {"condition": "service_healthy"}}
    assert proxy["depends_on"] == {"wits": {"condition": "service_healthy"}}
    assert "pg_isready" in pg["healthcheck"]["test"][1]
    assert any(health.router.routes[0].path in part for part in app["healthcheck"]["test"])


def test_wits_runs_as_scalable_replicas_behind_the_proxy_only(spec):
    app = spec["services"]["wits"]
    assert app["build"] == "." and app["deploy"]["replicas"] >= 2
    # A fixed name or a published port would stop `docker compose up --scale wits=3`.
    assert "container_name" not in app and "ports" not in app
    assert [name for name, s in spec["services"].items() if "ports" in s] == ["proxy"]
    env = app["environment"]
    assert env["WITS_HOST"] == "0.0.0.0" and env["WITS_DATA_DIR"] == "/data"
    assert env["WITS_DATABASE_URL"] == "postgresql+psycopg://wits:s3cret-Pw@postgres:5432/wits"
    assert env["FORWARDED_ALLOW_IPS"] == "*"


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
        for header in ("Host $http_host", "X-Forwarded-For", "X-Forwarded-Proto $scheme", "X-Real-IP"):
            assert f"proxy_set_header {header}" in block


def test_the_image_builds_the_app_and_serves_it():
    dockerfile = (ROOT / "Dockerfile").read_text()
    stages = re.findall(r"^FROM (\S+) AS (\w+)", dockerfile, re.M)
    assert [s[0].split(":")[0] for s in stages] == ["node", "python"] and stages[1][0] == "python:3.11-slim"
    assert "RUN npm ci" in dockerfile and "RUN npm run build" in dockerfile
    assert "requirements.lock" in dockerfile and "COPY --from=frontend" in dockerfile
    assert re.search(r"^USER wits$", dockerfile, re.M)
    assert re.search(r'^CMD \["wits", "serve"\]$', dockerfile, re.M)
    assert "WITS_FRONTEND_DIR=/app/frontend/dist" in dockerfile and "WITS_HOST=0.0.0.0" in dockerfile
