# kubectl apply -k deploy/k8s   (set the LLM key first: see secret.yaml)
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: locomem
resources:
  - namespace.yaml
  - configmap.yaml
  - secret.yaml
  - memory.yaml
  - prediction.yaml
