apiVersion: v1
kind: Namespace
metadata:
  name: locomem
  labels:
    pod-security.kubernetes.io/enforce: restricted
