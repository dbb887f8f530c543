# locomem on one site server with Docker Compose:
#   docker compose -f deploy/compose.yaml up -d --build
# The memory service keeps the LTM database in the `memory-data` volume; the
# prediction service uses it over gRPC and waits until it is healthy.
# LLM settings come from the environment (or an .env file next to this one):
#   LOCOMEM_BACKEND=openai LOCOMEM_LLM_BASE_URL=... LOCOMEM_LLM_MODEL=... LOCOMEM_LLM_API_KEY=...
name: locomem

x-hardening: &hardening
  read_only: true
  tmpfs: [/tmp]
  cap_drop: [ALL]
  security_opt: ["no-new-privileges:true"]
  restart: unless-stopped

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

volumes:
  memory-data:
