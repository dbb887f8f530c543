# Service configuration and non-secret settings. The YAML files are mounted
# at /etc/locomem; the env keys override them (see config/*.yaml).
apiVersion: v1
kind: ConfigMap
metadata:
  name: locomem-config
  labels: {app.kubernetes.io/part-of: locomem}
data:
  LOCOMEM_BACKEND: local
  LOCOMEM_LLM_BASE_URL: ""
  LOCOMEM_LLM_MODEL: gpt-4o
  LOCOMEM_LOG_FORMAT: json
  memory.yaml: |
    listen: 0.0.0.0:50051
    db: /var/lib/locomem/memory.db
    maintenance_interval_seconds: 300
    shutdown_grace_seconds: 10
