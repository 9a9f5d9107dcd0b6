# Prometheus scrape config for the services of deploy/docker-compose.yml:
# the coordinator and every replica of the worker service, each serving
# /metrics on port 9100 of the private `cluster` network (project
# `trivolve`: the network trivolve_cluster). Prometheus has to run on that
# network to reach them, e.g.
#
#   docker run -d --network trivolve_cluster -p 127.0.0.1:9090:9090 \
#     -v "$PWD/deploy/prometheus.yml:/etc/prometheus/prometheus.yml:ro" prom/prometheus
#
# (an image of your own choosing; deploy/ itself never pulls one). Outside
# compose, `trivolve coordinator --metrics ADDR` and `trivolve worker
# --metrics ADDR` serve the same text: list their ADDRs as static targets.
# deploy/grafana/check.py checks that every compose service with --metrics
# is scraped here on its port, and that the dashboard reads only metrics the
# binaries export.
global:
  scrape_interval: 15s
  evaluation_interval: 15s

scrape_configs:
  - job_name: trivolve-coordinator
    static_configs:
      - targets: ["coordinator:9100"]

  - job_name: trivolve-worker
    # The service name resolves to every replica, so scaling the workers
    # (--scale worker=N) needs no change here.
    dns_sd_configs:
      - names: ["worker"]
        type: A
        port: 9100
        refresh_interval: 15s
