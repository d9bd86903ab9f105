# halfcar dashboard: gunicorn serving app:server on port 8050.
#   docker build -t halfcar .
#   docker run --rm -p 8050:8050 -v halfcar-cache:/var/cache/halfcar halfcar
FROM python:3.11-slim-bookworm

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    NUMBA_CACHE_DIR=/opt/halfcar/numba-cache \
    HALFCAR_CACHE_DIR=/var/cache/halfcar \
    HALFCAR_BIND=0.0.0.0:8050 \
    WEB_CONCURRENCY=2

# libgomp1: the OpenMP runtime of numba's parallel layer (the slim image lacks it).
# hadolint ignore=DL3008
RUN apt-get update \
    && apt-get install -y --no-install-recommends libgomp1 \
    && rm -rf /var/lib/apt/lists/*

WORKDIR /app
COPY requirements.txt .
RUN pip install --no-cache-dir -r requirements.txt

RUN groupadd --gid 10001 halfcar \
    && useradd --create-home --uid 10001 --gid 10001 halfcar \
    && mkdir -p /opt/halfcar/numba-cache /var/cache/halfcar \
    && chown -R halfcar:halfcar /opt/halfcar /var/cache/halfcar

COPY --chown=halfcar:halfcar halfcar ./halfcar
COPY --chown=halfcar:halfcar assets ./assets
COPY --chown=halfcar:halfcar app.py gunicorn.conf.py ./

USER 10001:10001
# Compile the solver kernels now, into NUMBA_CACHE_DIR, so no worker pays it.
RUN python -m halfcar warmup

VOLUME ["/var/cache/halfcar"]
EXPOSE 8050
HEALTHCHECK --interval=30s --timeout=5s --start-period=30s --retries=3 \
    CMD ["python", "-c", "import sys, urllib.request; sys.exit(urllib.request.urlopen('http://127.0.0.1:8050/healthz', timeout=4).status != 200)"]
CMD ["gunicorn", "app:server"]
