# locomem-memory default configuration. Every key is optional; the values
# below are the built-in defaults (docs/METHOD.md's table). Unknown keys are
# rejected. Environment variables override the file (LOCOMEM_MEMORY_LISTEN,
# _DB, _METRICS_LISTEN, _INDEX, _SYNC, _MAINTENANCE_INTERVAL) and command-line
# flags override both (--listen, --db, --metrics-listen). Installed as
# /etc/locomem/memory.yaml by the Debian package (the systemd unit passes
# --db /var/lib/locomem/memory.db).
listen: 127.0.0.1:50061
db: locomem-memory.db              # SQLite LTM database (relative to the working directory)
metrics_listen: ""                 # e.g. 127.0.0.1:9461 for Prometheus (GET /metrics, role admin); "" = off
maintenance_interval_seconds: 300  # background decay + prune; 0 = only the RPC
shutdown_grace_seconds: 10         # in-flight calls may finish this long on SIGTERM
stm:
  retention_seconds: 45            # docs/METHOD.md: STM window
# ltm: (index: exact|hnsw, sync: full|normal, weights, penalty, reinforce,
# decay, hnsw: see docs/MEMORY.md). Defaults: exact index, synchronous=FULL
# (acknowledged adds survive a crash), the paper's weights.
security:                          # TLS, API tokens, rate limits: docs/SECURITY.md
  tls:
    cert_file: ""                  # PEM server certificate; set = TLS (env LOCOMEM_TLS_CERT_FILE)
    key_file: ""                   # its key (env LOCOMEM_TLS_KEY_FILE)
    client_ca_file: ""             # CA of client certificates: mTLS (env LOCOMEM_TLS_CLIENT_CA_FILE)
    require_client_cert: false     # (env LOCOMEM_TLS_REQUIRE_CLIENT_CERT)
  tokens_file: ""                  # every MemoryService RPC then needs an admin token (env LOCOMEM_TOKENS_FILE;
                                   # tokens also from LOCOMEM_API_TOKENS / LOCOMEM_API_TOKENS_FILE)
  rate_limit:
    client: {rate_per_second: 0, burst: 1}   # 0 = off
    session: {rate_per_second: 0, burst: 1}
    max_keys: 100000
