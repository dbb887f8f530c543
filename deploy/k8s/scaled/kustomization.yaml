# Scaled-out locomem: `kubectl apply -k deploy/k8s/scaled` instead of
# `kubectl apply -k deploy/k8s`. On top of the single-node base:
#  - locomem-memory is a Deployment of N replicas over one PostgreSQL LTM
#    (memory.yaml here) instead of the StatefulSet owning a SQLite file, the
#    DSN from the Secret locomem-postgres (postgres-secret.yaml), STM shared
#    in PostgreSQL, and maintenance claimed once per namespace by whichever
#    replica's pass comes first;
#  - the headless Service locomem-memory (base) resolves to every ready memory
#    pod, and each prediction pod round-robins over them with gRPC's own
#    balancer (--memory dns:///locomem-memory:50051, health-checked);
#  - locomem-prediction runs 2 replicas behind its Service;
#  - postgres.yaml: a single PostgreSQL 15 StatefulSet for trials. In
#    production point the DSN at a managed or replicated PostgreSQL instead
#    and drop it from `resources`.
# Back to one node: apply deploy/k8s again (delete the Deployment and
# PostgreSQL objects of this overlay first).
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: locomem
resources:
  - ../
  - postgres-secret.yaml
  - postgres.yaml
  - memory-config.yaml
  - memory-deployment.yaml
patches:
  # The base's StatefulSet (SQLite: exactly one writer) gives way to the Deployment.
  - target: {group: apps, version: v1, kind: StatefulSet, name: locomem-memory}
    patch: |-
      $patch: delete
      apiVersion: apps/v1
      kind: StatefulSet
      metadata:
        name: locomem-memory
  - target: {group: apps, version: v1, kind: Deployment, name: locomem-prediction}
    patch: |-
      - op: replace
        path: /spec/replicas
        value: 2
      - op: replace
        path: /spec/template/spec/containers/0/args
        value: ["--config", "/etc/locomem/prediction.yaml", "--listen", "0.0.0.0:50051",
                "--http-listen", "0.0.0.0:8080", "--memory", "dns:///locomem-memory:50051"]
