# wits scaled out: PostgreSQL, two (or more) wits replicas sharing one terrain volume, nginx in front.
#   cp deploy/.env.example .env        # then set POSTGRES_PASSWORD (and the rest) in .env
#   docker compose up -d --build       # http://127.0.0.1:8080/
#   docker compose up -d --scale wits=3 --scale worker=2
#   docker compose --profile s3 up -d  # also a MinIO object store for terrain files (s3://...)
# Secrets come from .env / the environment only; see docs/deployment.md.

x-wits-env: &wits-env
  WITS_HOST: 0.0.0.0
  WITS_PORT: "8000"
  WITS_DATA_DIR: /data
  WITS_DATABASE_URL: postgresql+psycopg://${POSTGRES_USER:-wits}:${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD in .env}@postgres:5432/${POSTGRES_DB:-wits}
  WITS_BOOTSTRAP_TOKEN: ${WITS_BOOTSTRAP_TOKEN:-}
  WITS_DEMO_PLAN: ${WITS_DEMO_PLAN:-1}
  WITS_MAX_UPLOAD_MB: ${WITS_MAX_UPLOAD_MB:-2048}
  WITS_JOBS_PER_USER: ${WITS_JOBS_PER_USER:-2}
  WITS_JOB_MAX_S: ${WITS_JOB_MAX_S:-7200}
  # X-Forwarded-* count only from the proxy service (its address, looked up by name), which sends the
  # address it saw: client addresses (login rate limits) and https (Secure cookies) come through.
  WITS_TRUSTED_PROXIES: proxy
  # Terrain files in S3-compatible object storage (docs/deployment.md "Object storage"): the
  # standard AWS variables, read by GDAL's /vsis3/; empty ones are ignored.
  WITS_TERRAIN_ROOTS: ${WITS_TERRAIN_ROOTS:-}
  WITS_TILE_STORE: ${WITS_TILE_STORE:-}
  AWS_ENDPOINT_URL: ${AWS_ENDPOINT_URL:-}
  AWS_REGION: ${AWS_REGION:-us-east-1}
  AWS_ACCESS_KEY_ID: ${AWS_ACCESS_KEY_ID:-}
  AWS_SECRET_ACCESS_KEY: ${AWS_SECRET_ACCESS_KEY:-}

x-web-env: &web-env
  <<: *wits-env
  WITS_JOB_RUNNER: "0"

services:
  postgres:
    image: postgres:17
    restart: unless-stopped
    environment:
      POSTGRES_USER: ${POSTGRES_USER:-wits}
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD in .env}
      POSTGRES_DB: ${POSTGRES_DB:-wits}
    volumes:
      - pg-data:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U \"$${POSTGRES_USER}\" -d \"$${POSTGRES_DB}\""]
      interval: 5s
      timeout: 3s
      retries: 10
      start_period: 10s
    networks: [backend]

  wits:
    build: .
    image: wits:latest
    restart: unless-stopped
    environment: *web-env
    # Replicas started together take turns migrating the schema and creating the first admin
    # (a PostgreSQL advisory lock), so all of them may start at once on a fresh database.
    deploy:
      replicas: 2
    volumes:
      - wits-data:/data
    expose:
      - "8000"
    healthcheck:
      test: ["CMD", "python", "-c",
             "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/api/health', timeout=2)"]
      interval: 10s
      timeout: 3s
      retries: 3
      start_period: 60s
    depends_on:
      postgres:
        condition: service_healthy
    networks: [backend]

  # Background jobs (docs/design.md §8.7): `wits worker` processes take them from the database, scaled
  # like the web replicas; the replicas run none themselves (WITS_JOB_RUNNER=0 above).
  worker:
    image: wits:latest
    restart: unless-stopped
    command: ["wits", "worker"]
    environment:
      <<: *wits-env
      # The healthcheck's heartbeat, in the container's own /tmp (wits writes it only when asked to).
      WITS_WORKER_ALIVE_FILE: /tmp/wits-worker.alive
    deploy:
      replicas: 1
    volumes:
      - wits-data:/data
    healthcheck:  # the worker touches this file every 10 s while its runner lives
      test: ["CMD", "python", "-c",
             "import os, sys, time; sys.exit(time.time() - os.path.getmtime('/tmp/wits-worker.alive') > 60)"]
      interval: 15s
      timeout: 3s
      retries: 3
      start_period: 30s
    depends_on:
      wits:
        condition: service_healthy
    networks: [backend]

  proxy:
    image: nginx:1.28-alpine
    restart: unless-stopped
    environment:
      WITS_MAX_UPLOAD_MB: ${WITS_MAX_UPLOAD_MB:-2048}
    volumes:
      - ./deploy/nginx/wits.conf.template:/etc/nginx/templates/default.conf.template:ro
      # The tile cache (proxy_cache_path in the template; at most 5 GB): losing it costs only a refill.
      - proxy-cache:/var/cache/nginx/wits-tiles
    # Loopback unless WITS_BIND says otherwise (put TLS in front before opening it up).
    ports:
      - "${WITS_BIND:-127.0.0.1}:${WITS_PUBLIC_PORT:-8080}:80"
    healthcheck:
      test: ["CMD", "wget", "-q", "-O", "/dev/null", "http://127.0.0.1/api/health"]
      interval: 10s
      timeout: 3s
      retries: 3
    depends_on:
      wits:
        condition: service_healthy
    networks: [backend]

  # Optional (`--profile s3`): an S3-compatible store on the backend network only, for terrain
  # files that replicas read without a shared volume. Compose interpolates every service, profile
  # or not, so the credentials cannot be `:?`-required here: the entrypoint refuses to start
  # without them instead of falling back to MinIO's well-known default login.
  minio:
    image: minio/minio:RELEASE.2025-04-22T22-12-26Z
    profiles: ["s3"]
    restart: unless-stopped
    environment:
      MINIO_ROOT_USER: ${MINIO_ROOT_USER:-}
      MINIO_ROOT_PASSWORD: ${MINIO_ROOT_PASSWORD:-}
    entrypoint: ["/bin/sh", "-c"]
    command:
      - >-
        test -n "$${MINIO_ROOT_USER}" && test "$${#MINIO_ROOT_PASSWORD}" -ge 8
        || { echo "set MINIO_ROOT_USER and MINIO_ROOT_PASSWORD (8+ characters) in .env" >&2; exit 1; };
        exec minio server /data --address :9000 --console-address :9001
    volumes:
      - minio-data:/data
    expose:
      - "9000"
    healthcheck:
      test: ["CMD", "mc", "ready", "local"]
      interval: 5s
      timeout: 3s
      retries: 10
      start_period: 10s
    networks: [backend]

  # One-shot: creates the terrain bucket (WITS_S3_BUCKET) once MinIO is healthy, then exits.
  minio-setup:
    image: minio/mc:RELEASE.2025-04-16T18-13-26Z
    profiles: ["s3"]
    restart: "no"
    environment:
      MINIO_ROOT_USER: ${MINIO_ROOT_USER:-}
      MINIO_ROOT_PASSWORD: ${MINIO_ROOT_PASSWORD:-}
      WITS_S3_BUCKET: ${WITS_S3_BUCKET:-wits-terrain}
    entrypoint: ["/bin/sh", "-c"]
    command:
      - >-
        mc alias set store http://minio:9000 "$${MINIO_ROOT_USER}" "$${MINIO_ROOT_PASSWORD}"
        && mc mb --ignore-existing "store/$${WITS_S3_BUCKET}"
    healthcheck:
      test: ["CMD", "mc", "alias", "list", "store"]
      interval: 5s
      timeout: 3s
      retries: 3
    depends_on:
      minio:
        condition: service_healthy
    networks: [backend]

volumes:
  pg-data:
  wits-data:
  minio-data:
  proxy-cache:

networks:
  backend:
