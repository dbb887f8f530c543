# A single PostgreSQL 15 for trials of the scaled deployment (official image,
# Debian-based). Not highly available: production uses a managed or
# replicated PostgreSQL (docs/DEPLOYMENT.md "Scaling out": backups, PITR).
apiVersion: v1
kind: Service
metadata:
  name: locomem-postgres
  labels: {app.kubernetes.io/name: locomem-postgres, app.kubernetes.io/part-of: locomem}
spec:
  selector: {app.kubernetes.io/name: locomem-postgres}
  ports:
    - {name: postgres, port: 5432, targetPort: postgres}
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: locomem-postgres
  labels: {app.kubernetes.io/name: locomem-postgres, app.kubernetes.io/part-of: locomem}
spec:
  serviceName: locomem-postgres
  replicas: 1
  selector:
    matchLabels: {app.kubernetes.io/name: locomem-postgres}
  template:
    metadata:
      labels: {app.kubernetes.io/name: locomem-postgres, app.kubernetes.io/part-of: locomem}
    spec:
      terminationGracePeriodSeconds: 60
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 999   # the image's postgres user
        runAsGroup: 999
        fsGroup: 999
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: postgres
          image: postgres:15-bookworm
          imagePullPolicy: IfNotPresent
          env:
            - {name: POSTGRES_DB, value: locomem}
            - {name: POSTGRES_USER, value: locomem}
            - name: POSTGRES_PASSWORD
              valueFrom: {secretKeyRef: {name: locomem-postgres, key: POSTGRES_PASSWORD}}
            - {name: PGDATA, value: /var/lib/postgresql/data/pgdata}
          ports:
            - {name: postgres, containerPort: 5432}
          readinessProbe:
            exec: {command: ["pg_isready", "-U", "locomem", "-d", "locomem"]}
            periodSeconds: 5
          livenessProbe:
            exec: {command: ["pg_isready", "-U", "locomem", "-d", "locomem"]}
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 6
          resources:
            requests: {cpu: 250m, memory: 512Mi}
            limits: {memory: 2Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: data, mountPath: /var/lib/postgresql/data}
            - {name: run, mountPath: /var/run/postgresql}
            - {name: tmp, mountPath: /tmp}
      volumes:
        - name: run
          emptyDir: {}
        - name: tmp
          emptyDir: {}
  volumeClaimTemplates:
    - metadata:
        name: data
      spec:
        accessModes: [ReadWriteOnce]
        resources:
          requests: {storage: 20Gi}
