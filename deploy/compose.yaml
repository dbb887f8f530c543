# locomem on one site server with Docker Compose:
#   docker compose -f deploy/compose.yaml up -d --build
# The memory service keeps the LTM database in the `memory-data` volume; the
# prediction service uses it over gRPC and waits until it is healthy.
# LLM settings come from the environment (or an .env file next to this one):
#   LOCOMEM_BACKEND=openai LOCOMEM_LLM_BASE_URL=... LOCOMEM_LLM_MODEL=... LOCOMEM_LLM_API_KEY=...
#
# Profile `scaled` (docs/DEPLOYMENT.md "Scaling out"), instead of the two
# services above: PostgreSQL, two memory replicas sharing its LTM, two
# prediction replicas using both memory replicas (gRPC round_robin over the
# `memory-pool` alias), haproxy in front (gRPC 50051, REST 8080):
#   cp deploy/env.example deploy/.env   # then set LOCOMEM_PG_PASSWORD
#   docker compose -f deploy/compose.yaml --profile scaled up -d --build \
#     postgres memory-1 memory-2 prediction-1 prediction-2 haproxy
name: locomem

x-hardening: &hardening
  read_only: true
  tmpfs: [/tmp]
  cap_drop: [ALL]
  security_opt: ["no-new-privileges:true"]
  restart: unless-stopped

# --- profile `scaled`: the shared parts of the replicas ----------------------
x-memory-replica: &memory-replica
  <<: *hardening
  profiles: [scaled]
  build:
    context: ..
    dockerfile: deploy/Dockerfile
    target: memory
  image: locomem-memory:0.1.0
  # ltm.store: postgres (scaled/memory.yaml); the password comes from deploy/.env.
  command: ["--config", "/etc/locomem/memory.yaml", "--listen", "0.0.0.0:50051", "--db", "/tmp/unused.db"]
  environment: &memory-env
    LOCOMEM_PG_DSN: "host=postgres port=5432 dbname=locomem user=locomem password=${LOCOMEM_PG_PASSWORD:-} connect_timeout=5"
  volumes:
    - ./scaled/memory.yaml:/etc/locomem/memory.yaml:ro
  depends_on:
    postgres:
      condition: service_healthy
  healthcheck:
    test: ["CMD", "/usr/bin/locomem-probe", "--addr", "127.0.0.1:50051", "--timeout", "3"]
    interval: 10s
    timeout: 5s
    retries: 5
    start_period: 30s

x-prediction-replica: &prediction-replica
  <<: *hardening
  profiles: [scaled]
  build:
    context: ..
    dockerfile: deploy/Dockerfile
    target: prediction
  image: locomem-prediction:0.1.0
  # Every memory replica behind one name: gRPC resolves all its addresses and
  # round-robins the calls over the healthy ones (docs/CONFIGURATION.md).
  command: ["--config", "/etc/locomem/prediction.yaml", "--listen", "0.0.0.0:50051",
            "--http-listen", "0.0.0.0:8080", "--memory", "dns:///memory-pool:50051"]
  environment:
    LOCOMEM_BACKEND: ${LOCOMEM_BACKEND:-local}
    LOCOMEM_LLM_BASE_URL: ${LOCOMEM_LLM_BASE_URL:-}
    LOCOMEM_LLM_MODEL: ${LOCOMEM_LLM_MODEL:-}
    LOCOMEM_LLM_API_KEY: ${LOCOMEM_LLM_API_KEY:-}
    LOCOMEM_LOG_FORMAT: json
  depends_on:
    memory-1:
      condition: service_healthy
    memory-2:
      condition: service_healthy
  healthcheck:
    test: ["CMD", "/usr/bin/locomem-probe", "--addr", "127.0.0.1:50051", "--timeout", "3"]
    interval: 10s
    timeout: 5s
    retries: 5
    start_period: 20s

services:
  memory:
    <<: *hardening
    build:
      context: ..
      dockerfile: deploy/Dockerfile
      target: memory
    image: locomem-memory:0.1.0
    command: ["--config", "/etc/locomem/memory.yaml", "--listen", "0.0.0.0:50051",
              "--db", "/var/lib/locomem/memory.db"]
    volumes:
      - memory-data:/var/lib/locomem
    healthcheck:
      test: ["CMD", "/usr/bin/locomem-probe", "--addr", "127.0.0.1:50051", "--timeout", "3"]
      interval: 10s
      timeout: 5s
      retries: 5
      start_period: 20s

  prediction:
    <<: *hardening
    build:
      context: ..
      dockerfile: deploy/Dockerfile
      target: prediction
    image: locomem-prediction:0.1.0
    command: ["--config", "/etc/locomem/prediction.yaml", "--listen", "0.0.0.0:50051",
              "--http-listen", "0.0.0.0:8080", "--memory", "memory:50051"]
    environment:
      LOCOMEM_BACKEND: ${LOCOMEM_BACKEND:-local}
      LOCOMEM_LLM_BASE_URL: ${LOCOMEM_LLM_BASE_URL:-}
      LOCOMEM_LLM_MODEL: ${LOCOMEM_LLM_MODEL:-}
      LOCOMEM_LLM_API_KEY: ${LOCOMEM_LLM_API_KEY:-}
      LOCOMEM_LOG_FORMAT: json
    ports:
      - "50051:50051"
      - "8080:8080"
    depends_on:
      memory:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "/usr/bin/locomem-probe", "--addr", "127.0.0.1:50051", "--timeout", "3"]
      interval: 10s
      timeout: 5s
      retries: 5
      start_period: 20s

  # --- profile `scaled` --------------------------------------------------------
  postgres:
    profiles: [scaled]
    image: postgres:15-bookworm  # the official image, Debian-based
    environment:
      POSTGRES_DB: locomem
      POSTGRES_USER: locomem
      POSTGRES_PASSWORD: ${LOCOMEM_PG_PASSWORD:-}  # from deploy/.env
    volumes:
      - pg-data:/var/lib/postgresql/data
    restart: unless-stopped
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "locomem", "-d", "locomem"]
      interval: 5s
      timeout: 5s
      retries: 10
      start_period: 20s

  memory-1:
    <<: *memory-replica
    networks:
      default:
        aliases: [memory-pool]

  memory-2:
    <<: *memory-replica
    networks:
      default:
        aliases: [memory-pool]

  prediction-1:
    <<: *prediction-replica

  prediction-2:
    <<: *prediction-replica

  haproxy:
    profiles: [scaled]
    image: haproxy:2.6
    # deploy/haproxy/haproxy.cfg's defaults name prediction-1 and prediction-2.
    volumes:
      - ./haproxy/haproxy.cfg:/usr/local/etc/haproxy/haproxy.cfg:ro
    environment:
      LOCOMEM_LB_STATS_BIND: 0.0.0.0:8404
    ports:
      - "50051:50051"
      - "8080:8080"
      - "127.0.0.1:8404:8404"
    depends_on:
      prediction-1:
        condition: service_healthy
      prediction-2:
        condition: service_healthy
    restart: unless-stopped
    read_only: true
    cap_drop: [ALL]
    security_opt: ["no-new-privileges:true"]
    # The health checks are haproxy's own: GET /readyz on every replica each
    # second (deploy/haproxy/haproxy.cfg); its stats page is on 127.0.0.1:8404.

volumes:
  memory-data:
  pg-data:
