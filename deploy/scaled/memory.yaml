# locomem-memory as one of several replicas over one PostgreSQL LTM
# (deploy/compose.yaml profile `scaled`, deploy/k8s/scaled). The DSN, with its
# password, comes from the environment (LOCOMEM_PG_DSN), never from this file.
listen: 0.0.0.0:50051
metrics_listen: 0.0.0.0:9461       # Prometheus: locomem_memory_ltm_follow_lag_seconds, ...
# Every replica runs the background maintenance pass; each namespace is
# claimed in PostgreSQL (advisory lock + last run), so it is maintained once
# per interval whichever replicas are alive.
maintenance_interval_seconds: 300
shutdown_grace_seconds: 10
stm:
  store: postgres                  # every replica shares each session's STM
ltm:
  store: postgres
  index: hnsw                      # rebuilt from PostgreSQL at start
  postgres:
    max_lag_seconds: 5             # NOT_SERVING while further behind the shared database
