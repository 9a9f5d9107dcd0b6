# The coordinator: one pod (a StatefulSet of 1, so its job database keeps
# its volume across restarts and rescheduling) and the Service that workers
# and clients dial. Tokens come from the Secret `trivolve-tokens`
# (deploy/k8s/create-secrets.sh). Apply with: kubectl -n NS apply -f deploy/k8s/
apiVersion: v1
kind: Service
metadata:
  name: trivolve-coordinator
  labels:
    app.kubernetes.io/name: trivolve
    app.kubernetes.io/component: coordinator
spec:
  selector:
    app.kubernetes.io/name: trivolve
    app.kubernetes.io/component: coordinator
  ports:
    - name: grpc
      port: 7070
      targetPort: grpc
      appProtocol: grpc
    - name: metrics
      port: 9100
      targetPort: metrics
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: trivolve-coordinator
  labels:
    app.kubernetes.io/name: trivolve
    app.kubernetes.io/component: coordinator
spec:
  # One writer of the job database: never more than one replica.
  replicas: 1
  serviceName: trivolve-coordinator
  selector:
    matchLabels:
      app.kubernetes.io/name: trivolve
      app.kubernetes.io/component: coordinator
  template:
    metadata:
      labels:
        app.kubernetes.io/name: trivolve
        app.kubernetes.io/component: coordinator
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9100"
        prometheus.io/path: /metrics
    spec:
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: coordinator
          image: trivolve:dev
          imagePullPolicy: IfNotPresent
          args:
            - coordinator
            - --listen=0.0.0.0:7070
            - --data-dir=/data
            - --client-tokens=/run/secrets/trivolve/client.token
            - --worker-tokens=/run/secrets/trivolve/worker.token
            - --metrics=0.0.0.0:9100
            - --log-format=json
          ports:
            - name: grpc
              containerPort: 7070
            - name: metrics
              containerPort: 9100
          # The native gRPC probe asks grpc.health.v1 (no token needed). It
          # speaks plaintext only: with --tls-cert, probe httpGet /healthz on
          # the metrics port instead.
          startupProbe:
            grpc:
              port: 7070
            periodSeconds: 2
            failureThreshold: 60
          livenessProbe:
            grpc:
              port: 7070
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          readinessProbe:
            grpc:
              port: 7070
            periodSeconds: 5
            timeoutSeconds: 3
          resources:
            requests:
              cpu: 500m
              memory: 512Mi
            limits:
              cpu: "2"
              memory: 2Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: data
              mountPath: /data
            - name: tokens
              mountPath: /run/secrets/trivolve
              readOnly: true
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: tokens
          secret:
            secretName: trivolve-tokens
            defaultMode: 0440
        - name: tmp
          emptyDir:
            sizeLimit: 1Gi
  volumeClaimTemplates:
    - metadata:
        name: data
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests:
            storage: 10Gi
