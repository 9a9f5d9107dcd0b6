# A trivolve cluster on one machine: one coordinator (its job database on the
# named volume `data`) and workers, on a private network.
#
#   deploy/build-image.sh                 # the image trivolve:dev, built here, nothing pulled
#   deploy/gen-secrets.sh                 # tokens into deploy/secrets/ (git-ignored)
#   docker compose -f deploy/docker-compose.yml -p trivolve up -d --scale worker=3
#
# (`docker-compose` works the same.) The coordinator's gRPC port and metrics
# are published on 127.0.0.1 only; workers publish nothing, so any number of
# them can run. Variables (defaults in brackets): TRIVOLVE_IMAGE
# [trivolve:dev], TRIVOLVE_PORT [7070], TRIVOLVE_METRICS_PORT [9100],
# TRIVOLVE_WORKER_THREADS [1], TRIVOLVE_HEARTBEAT_TIMEOUT [10],
# TRIVOLVE_EPOCH_DEADLINE [600] (seconds; deploy/test-cluster.sh sets them
# short), TRIVOLVE_SECRETS_DIR [./secrets].

services:
  coordinator:
    image: ${TRIVOLVE_IMAGE:-trivolve:dev}
    command:
      - coordinator
      - --listen=0.0.0.0:7070
      - --data-dir=/data
      - --client-tokens=/run/secrets/client_token
      - --worker-tokens=/run/secrets/worker_token
      - --metrics=0.0.0.0:9100
      - --heartbeat-timeout=${TRIVOLVE_HEARTBEAT_TIMEOUT:-10}
      - --epoch-deadline=${TRIVOLVE_EPOCH_DEADLINE:-600}
      - --log-format=json
    environment:
      # What the image's HEALTHCHECK (`trivolve health`) asks.
      TRIVOLVE_HEALTH_GRPC: http://127.0.0.1:7070
    ports:
      - "127.0.0.1:${TRIVOLVE_PORT:-7070}:7070"
      - "127.0.0.1:${TRIVOLVE_METRICS_PORT:-9100}:9100"
    volumes:
      - data:/data
    secrets:
      - client_token
      - worker_token
    networks:
      - cluster
      - edge
    restart: unless-stopped
    stop_grace_period: 10s

  worker:
    image: ${TRIVOLVE_IMAGE:-trivolve:dev}
    command:
      - worker
      - --coordinator=http://coordinator:7070
      - --token-file=/run/secrets/worker_token
      # The cluster network is private and plaintext by design (the edge
      # network alone is published); without this the worker refuses to send
      # its token over http:// to a non-loopback address.
      - --allow-plaintext
      - --threads=${TRIVOLVE_WORKER_THREADS:-1}
      - --metrics=0.0.0.0:9100
      - --log-format=json
    environment:
      TRIVOLVE_HEALTH_HTTP: http://127.0.0.1:9100/healthz
    secrets:
      - worker_token
    networks:
      - cluster
    depends_on:
      - coordinator
    restart: unless-stopped
    deploy:
      replicas: 3

volumes:
  data:

networks:
  # Coordinator and workers only; no route out.
  cluster:
    internal: true
  # Carries the coordinator's published ports to the host.
  edge: {}

# Written by deploy/gen-secrets.sh (TRIVOLVE_SECRETS_DIR moves them; the
# cluster test uses its own).
secrets:
  client_token:
    file: ${TRIVOLVE_SECRETS_DIR:-./secrets}/client.token
  worker_token:
    file: ${TRIVOLVE_SECRETS_DIR:-./secrets}/worker.token
