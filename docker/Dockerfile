# Celtic Canvas service image. Build from the repository root:
#   docker build -f docker/Dockerfile -t celtic-canvas .
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

# cairosvg needs the Cairo library at run time (no fonts: our SVGs have no text).
RUN apt-get update \
    && apt-get install -y --no-install-recommends libcairo2 \
    && rm -rf /var/lib/apt/lists/*

RUN useradd --create-home --uid 10001 --user-group celtic \
    && mkdir /data \
    && chown celtic:celtic /data

WORKDIR /app

# Dependencies in their own layer: it is rebuilt only when pyproject.toml or the pins
# change. The versions are the tested ones (constraints.txt), as in CI.
COPY pyproject.toml constraints.txt ./
RUN python -c "import tomllib; print('\n'.join(tomllib.load(open('pyproject.toml', 'rb'))['project']['dependencies']))" \
        > /tmp/requirements.txt \
    && pip install -r /tmp/requirements.txt -c constraints.txt \
    && rm /tmp/requirements.txt

# The project itself, without touching the dependencies installed above.
COPY README.md ./
COPY engine ./engine
COPY schemas ./schemas
COPY service ./service
RUN pip install --no-deps . \
    && rm -rf build ./*.egg-info

USER celtic

# The SQLite database and the render cache live on this volume.
ENV CELTIC_DATA_DIR=/data
VOLUME ["/data"]

EXPOSE 8000

HEALTHCHECK --interval=30s --timeout=5s --start-period=20s --retries=3 \
    CMD ["python", "-c", "import sys, urllib.request; sys.exit(0 if urllib.request.urlopen('http://127.0.0.1:8000/healthz', timeout=4).status == 200 else 1)"]

CMD ["celtic", "serve", "--host", "0.0.0.0", "--port", "8000"]
