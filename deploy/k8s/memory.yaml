# locomem-memory: one replica owning the SQLite LTM database on a PVC.
apiVersion: v1
kind: Service
metadata:
  name: locomem-memory
  labels: {app.kubernetes.io/name: locomem-memory, app.kubernetes.io/part-of: locomem}
spec:
  clusterIP: None  # headless: the StatefulSet's stable DNS name
  selector: {app.kubernetes.io/name: locomem-memory}
  ports:
    - {name: grpc, port: 50051, targetPort: grpc, appProtocol: kubernetes.io/h2c}
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: locomem-memory
  labels: {app.kubernetes.io/name: locomem-memory, app.kubernetes.io/part-of: locomem}
spec:
  serviceName: locomem-memory
  replicas: 1  # SQLite: exactly one writer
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
      containers:
        - name: memory
          image: locomem-memory:0.1.0
          imagePullPolicy: IfNotPresent
          args: ["--config", "/etc/locomem/memory.yaml", "--listen", "0.0.0.0:50051",
                 "--db", "/var/lib/locomem/memory.db"]
          ports:
            - {name: grpc, containerPort: 50051}
          startupProbe:
            grpc: {port: 50051}
            periodSeconds: 2
            failureThreshold: 30
          readinessProbe:
            grpc: {port: 50051}
            periodSeconds: 5
          livenessProbe:
            exec:
              command: ["/usr/bin/locomem-probe", "--addr", "127.0.0.1:50051", "--timeout", "3"]
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          resources:
            requests: {cpu: 250m, memory: 256Mi}
            limits: {memory: 2Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: data, mountPath: /var/lib/locomem}
            - {name: config, mountPath: /etc/locomem/memory.yaml, subPath: memory.yaml, readOnly: true}
            - {name: tmp, mountPath: /tmp}
      volumes:
        - name: config
          configMap: {name: locomem-config}
        - name: tmp
          emptyDir: {}
  volumeClaimTemplates:
    - metadata:
        name: data
      spec:
        accessModes: [ReadWriteOnce]
        resources:
          requests: {storage: 5Gi}
