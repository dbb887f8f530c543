# locomem-prediction: stateless (STM and LTM live in locomem-memory).
apiVersion: v1
kind: Service
metadata:
  name: locomem-prediction
  labels: {app.kubernetes.io/name: locomem-prediction, app.kubernetes.io/part-of: locomem}
spec:
  selector: {app.kubernetes.io/name: locomem-prediction}
  ports:
    - {name: grpc, port: 50051, targetPort: grpc, appProtocol: kubernetes.io/h2c}
    - {name: http, port: 8080, targetPort: http}
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: locomem-prediction
  labels: {app.kubernetes.io/name: locomem-prediction, app.kubernetes.io/part-of: locomem}
spec:
  # One replica keeps a worker session's events on one process (ordering per
  # session); gateways holding one stream each can be spread over more.
  replicas: 1
  selector:
    matchLabels: {app.kubernetes.io/name: locomem-prediction}
  template:
    metadata:
      labels: {app.kubernetes.io/name: locomem-prediction, app.kubernetes.io/part-of: locomem}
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
        - name: prediction
          image: locomem-prediction:0.1.0
          imagePullPolicy: IfNotPresent
          args: ["--config", "/etc/locomem/prediction.yaml", "--listen", "0.0.0.0:50051",
                 "--http-listen", "0.0.0.0:8080", "--memory", "locomem-memory:50051"]
          env:
            - name: LOCOMEM_BACKEND
              valueFrom: {configMapKeyRef: {name: locomem-config, key: LOCOMEM_BACKEND}}
            - name: LOCOMEM_LLM_BASE_URL
              valueFrom: {configMapKeyRef: {name: locomem-config, key: LOCOMEM_LLM_BASE_URL}}
            - name: LOCOMEM_LLM_MODEL
              valueFrom: {configMapKeyRef: {name: locomem-config, key: LOCOMEM_LLM_MODEL}}
            - name: LOCOMEM_LOG_FORMAT
              valueFrom: {configMapKeyRef: {name: locomem-config, key: LOCOMEM_LOG_FORMAT}}
            - name: LOCOMEM_LLM_API_KEY
              valueFrom: {secretKeyRef: {name: locomem-llm, key: LOCOMEM_LLM_API_KEY, optional: true}}
          ports:
            - {name: grpc, containerPort: 50051}
            - {name: http, containerPort: 8080}
          # Liveness is "the process answers" (/healthz): a memory outage makes
          # the service NOT_SERVING (readiness) but must not restart it.
          startupProbe:
            httpGet: {path: /healthz, port: http}
            periodSeconds: 2
            failureThreshold: 30
          readinessProbe:
            grpc: {port: 50051}
            periodSeconds: 5
          livenessProbe:
            httpGet: {path: /healthz, port: http}
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          resources:
            requests: {cpu: 500m, memory: 256Mi}
            limits: {memory: 2Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: tmp, mountPath: /tmp}
            - {name: state, mountPath: /var/lib/locomem}
      volumes:
        - name: tmp
          emptyDir: {}
        - name: state
          emptyDir: {}
