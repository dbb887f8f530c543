# locomem-memory as one of several replicas over one PostgreSQL LTM (the same
# file as deploy/scaled/memory.yaml). The DSN comes from LOCOMEM_PG_DSN.
apiVersion: v1
kind: ConfigMap
metadata:
  name: locomem-memory-scaled
  labels: {app.kubernetes.io/part-of: locomem}
data:
  memory.yaml: |
    listen: 0.0.0.0:50051
    metrics_listen: 0.0.0.0:9461
    maintenance_interval_seconds: 300  # every replica; each namespace is claimed once per interval
    shutdown_grace_seconds: 10
    stm:
      store: postgres                  # every replica shares each session's STM
    ltm:
      store: postgres
      index: hnsw
      postgres:
        max_lag_seconds: 5
