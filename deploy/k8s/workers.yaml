# Workers: stateless, any number (kubectl scale deployment/trivolve-worker
# --replicas=N). Each dials the coordinator's Service and presents the worker
# token from the Secret `trivolve-tokens`.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: trivolve-worker
  labels:
    app.kubernetes.io/name: trivolve
    app.kubernetes.io/component: worker
spec:
  replicas: 3
  selector:
    matchLabels:
      app.kubernetes.io/name: trivolve
      app.kubernetes.io/component: worker
  template:
    metadata:
      labels:
        app.kubernetes.io/name: trivolve
        app.kubernetes.io/component: worker
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9100"
        prometheus.io/path: /metrics
    spec:
      # A worker holds nothing durable: a killed one costs only replayed epochs.
      terminationGracePeriodSeconds: 5
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: worker
          image: trivolve:dev
          imagePullPolicy: IfNotPresent
          args:
            - worker
            - --coordinator=http://trivolve-coordinator:7070
            - --token-file=/run/secrets/trivolve/worker.token
            # Pod-to-pod traffic to the coordinator's ClusterIP service is
            # plaintext by design (put TLS in front, or use https:// with
            # --ca, where the pod network is not trusted); without this the
            # worker refuses to send its token over http:// to a non-loopback address.
            - --allow-plaintext
            # As many island threads as the CPU limit.
            - --threads=2
            - --metrics=0.0.0.0:9100
            - --log-format=json
          ports:
            - name: metrics
              containerPort: 9100
          # Alive while the process serves; ready while attached to the coordinator.
          livenessProbe:
            httpGet:
              path: /healthz
              port: metrics
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          readinessProbe:
            httpGet:
              path: /readyz
              port: metrics
            periodSeconds: 5
            timeoutSeconds: 3
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
            limits:
              cpu: "2"
              memory: 2Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: tokens
              mountPath: /run/secrets/trivolve
              readOnly: true
      volumes:
        - name: tokens
          secret:
            secretName: trivolve-tokens
            defaultMode: 0440
            items:
              - key: worker.token
                path: worker.token
