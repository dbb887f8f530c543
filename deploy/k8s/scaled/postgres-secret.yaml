# The PostgreSQL password and the memory replicas' DSN. Do not commit real
# values: create the Secret from files instead of editing this manifest, e.g.
#   pw=$(openssl rand -hex 24)
#   kubectl -n locomem create secret generic locomem-postgres \
#     --from-literal=POSTGRES_PASSWORD="$pw" \
#     --from-literal=LOCOMEM_PG_DSN="host=locomem-postgres dbname=locomem user=locomem password=$pw connect_timeout=5" \
#     --dry-run=client -o yaml | kubectl apply -f -
# (with a managed PostgreSQL: its host, sslmode=verify-full and sslrootcert).
apiVersion: v1
kind: Secret
metadata:
  name: locomem-postgres
  labels: {app.kubernetes.io/part-of: locomem}
type: Opaque
stringData:
  POSTGRES_PASSWORD: ""
  LOCOMEM_PG_DSN: ""
