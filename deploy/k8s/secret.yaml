# The LLM API key (only needed with LOCOMEM_BACKEND=openai). Do not commit a
# real key: create it from a file instead of editing this manifest:
#   kubectl -n locomem create secret generic locomem-llm \
#     --from-file=LOCOMEM_LLM_API_KEY=./llm-api-key --dry-run=client -o yaml | kubectl apply -f -
apiVersion: v1
kind: Secret
metadata:
  name: locomem-llm
  labels: {app.kubernetes.io/part-of: locomem}
type: Opaque
stringData:
  LOCOMEM_LLM_API_KEY: ""
