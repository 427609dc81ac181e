# wits as a container image: the web app built by node, served by `wits serve` on python:3.11-slim.
# Used by docker-compose.yml (PostgreSQL + replicas + nginx); see docs/deployment.md.

FROM node:22-slim AS frontend
WORKDIR /src/frontend
# Dependencies first, so an edit to the sources does not reinstall them.
COPY frontend/package.json frontend/package-lock.json ./
RUN npm ci --no-audit --no-fund --loglevel=error
COPY frontend/ ./
RUN npm run build

FROM python:3.11-slim AS app
ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PIP_NO_CACHE_DIR=1 \
    NUMBA_CACHE_DIR=/app/numba-cache
WORKDIR /app
# The lock pins every version; used as constraints it installs exactly the runtime set at those
# versions (the test tools in the lock - pytest, playwright, schemathesis - stay out of the image).
COPY backend/requirements.lock backend/pyproject.toml /app/backend/
COPY backend/wits /app/backend/wits
# The solvers compiled into the image's numba cache: a replica is ready in a second, not a minute.
RUN pip install -c /app/backend/requirements.lock /app/backend \
    && rm -rf /app/backend/build \
    && python -c "from wits.warmup import warm_up; warm_up()" \
    && chmod -R a+rX /app/numba-cache
COPY --from=frontend /src/frontend/dist /app/frontend/dist

# A user of its own; /data belongs to it, so a fresh named volume mounted there is writable.
RUN useradd --system --uid 10001 --home-dir /data wits && mkdir -p /data && chown wits:wits /data
USER wits
ENV WITS_HOST=0.0.0.0 \
    WITS_PORT=8000 \
    WITS_DATA_DIR=/data \
    WITS_FRONTEND_DIR=/app/frontend/dist
VOLUME ["/data"]
EXPOSE 8000
HEALTHCHECK --interval=10s --timeout=3s --start-period=60s --retries=3 \
    CMD ["python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/api/health', timeout=2)"]
CMD ["wits", "serve"]
