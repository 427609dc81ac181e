# wits scaled out: PostgreSQL, two (or more) wits replicas sharing one terrain volume, nginx in front.
#   cp deploy/.env.example .env        # then set POSTGRES_PASSWORD (and the rest) in .env
#   docker compose up -d --build       # http://127.0.0.1:8080/
#   docker compose up -d --scale wits=3
# Secrets come from .env / the environment only; see docs/deployment.md.

x-wits-env: &wits-env
  WITS_HOST: 0.0.0.0
  WITS_PORT: "8000"
  WITS_DATA_DIR: /data
  WITS_DATABASE_URL: postgresql+psycopg://${POSTGRES_USER:-wits}:${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD in .env}@postgres:5432/${POSTGRES_DB:-wits}
  WITS_BOOTSTRAP_TOKEN: ${WITS_BOOTSTRAP_TOKEN:-}
  WITS_MAX_UPLOAD_MB: ${WITS_MAX_UPLOAD_MB:-2048}
  # Only the proxy reaches the replicas (no published port), so its X-Forwarded-* headers are
  # trusted: client addresses (login rate limits) and https (Secure cookies) come through.
  FORWARDED_ALLOW_IPS: "*"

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
    environment: *wits-env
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

  proxy:
    image: nginx:1.28-alpine
    restart: unless-stopped
    environment:
      WITS_MAX_UPLOAD_MB: ${WITS_MAX_UPLOAD_MB:-2048}
    volumes:
      - ./deploy/nginx/wits.conf.template:/etc/nginx/templates/default.conf.template:ro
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

volumes:
  pg-data:
  wits-data:

networks:
  backend:
