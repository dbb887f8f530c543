# locomem-memory: N stateless replicas over one PostgreSQL LTM (STM stays per
# replica). The base's headless Service locomem-memory selects these pods:
# its DNS name lists every ready one, for the prediction pods' round_robin.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: locomem-memory
  labels: {app.kubernetes.io/name: locomem-memory, app.kubernetes.io/part-of: locomem}
spec:
  replicas: 2
  strategy:
    rollingUpdate: {maxUnavailable: 0, maxSurge: 1}
  selector:
    matchLabels: {app.kubernetes.io/name: locomem-memory}
  template:
    metadata:
      labels: {app.kubernetes.io/name: locomem-memory, app.kubernetes.io/part-of: locomem}
    spec:
      terminationGracePeriodSeconds: 30
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels: {app.kubernetes.io/name: locomem-memory}
      containers:
        - name: memory
          image: locomem-memory:0.1.0
          imagePullPolicy: IfNotPresent
          args: ["--config", "/etc/locomem/memory.yaml", "--listen", "0.0.0.0:50051",
                 "--db", "/tmp/unused.db"]
          env:
            - name: LOCOMEM_PG_DSN
              valueFrom: {secretKeyRef: {name: locomem-postgres, key: LOCOMEM_PG_DSN}}
          ports:
            - {name: grpc, containerPort: 50051}
            - {name: metrics, containerPort: 9461}
          startupProbe:
            grpc: {port: 50051}
            periodSeconds: 2
            failureThreshold: 60   # the HNSW index is rebuilt from PostgreSQL at start
          # NOT_SERVING while the LTM lags the database (ltm.postgres.max_lag_seconds):
          # the pod leaves the Service's DNS answers and the clients' rotation.
          readinessProbe:
            grpc: {port: 50051}
            periodSeconds: 5
          livenessProbe:
            exec:
              command: ["/usr/bin/locomem-probe", "--addr", "127.0.0.1:50051", "--timeout", "3"]
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 6
          resources:
            requests: {cpu: 250m, memory: 256Mi}
            limits: {memory: 2Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: config, mountPath: /etc/locomem/memory.yaml, subPath: memory.yaml, readOnly: true}
            - {name: tmp, mountPath: /tmp}
      volumes:
        - name: config
          configMap: {name: locomem-memory-scaled}
        - name: tmp
          emptyDir: {}
