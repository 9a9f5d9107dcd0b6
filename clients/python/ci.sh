#!/usr/bin/env bash
# CI of the Python package (called by .ci/run after the quick start, which
# builds target/release/trivolve): a fresh virtualenv, `pip install
# ./clients/python` alone (the gRPC stubs are generated from proto/ there, and
# setuptools-rust compiles the in-process optimizer, crates/trivolve-python,
# into the workspace's target directory, reusing what the quick start built),
# then pytest, tqdm, matplotlib, cryptography (the TLS test's certificates),
# promql-parser and PyYAML (deploy/grafana/check.py), ruff (lint and format);
# a coordinator and a worker from the built binary on 127.0.0.1; the tests
# (the client's against them, the in-process optimizer's against the CLI),
# the example, and the Grafana dashboard checked against the metrics both
# servers export. The servers are always stopped; any failure fails loudly.
set -euo pipefail
cd "$(dirname "$0")/../.."
ROOT=$PWD
BIN=${TRIVOLVE_BIN:-${CARGO_TARGET_DIR:-$ROOT/target}/release/trivolve}
[[ -x $BIN ]] || { echo "python: no $BIN (cargo build --release -p trivolve-cli, or set TRIVOLVE_BIN)" >&2; exit 1; }
export TRIVOLVE_BIN=$BIN

WORK=$(mktemp -d "${TMPDIR:-/tmp}/trivolve-python-ci.XXXXXX")
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  rm -rf "$WORK"
}
trap cleanup EXIT
fail() {
  echo "python: $*" >&2
  for log in "$WORK"/*.log; do [[ -f $log ]] && { echo "--- $log" >&2; tail -n 20 "$log" >&2; }; done
  exit 1
}

echo "== python: pip install ./clients/python in a fresh virtualenv"
VENV=$WORK/venv
python3 -m venv "$VENV"
PY=$VENV/bin/python
"$PY" -m pip install --quiet --upgrade pip
CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$ROOT/target} "$PY" -m pip install --quiet "$ROOT/clients/python" \
  || fail "pip install ./clients/python failed"
# The package alone imports, stubs and bindings included, before anything else is installed.
"$PY" -c "import trivolve, trivolve.v1.jobs_pb2_grpc, trivolve._native; print('python: trivolve', trivolve.__version__, 'installed')" \
  || fail "the installed package does not import"
"$PY" -m pip install --quiet pytest tqdm matplotlib cryptography promql-parser pyyaml ruff \
  || fail "pip install of the test tools failed"

echo "== python: ruff check, ruff format --check (settings: clients/python/pyproject.toml)"
(cd "$ROOT/clients/python" && "$VENV/bin/ruff" check . ../../deploy/grafana && "$VENV/bin/ruff" format --check . ../../deploy/grafana) \
  || fail "ruff: fix with: cd clients/python && ruff check --fix . ../../deploy/grafana && ruff format . ../../deploy/grafana"

echo "== python: a coordinator and a worker ($BIN)"
# The metrics address each server binds (port 0: any free one), from its log.
metrics_of() {
  local log=$1 url=""
  for _ in $(seq 1 100); do
    url=$(grep -o 'metrics on http://[^ ]*/metrics' "$log" | head -n 1 | cut -d' ' -f3 || true)
    [[ -n $url ]] && { echo "$url"; return 0; }
    sleep 0.1
  done
  return 1
}
"$BIN" coordinator --listen 127.0.0.1:0 --data-dir "$WORK/data" --metrics 127.0.0.1:0 \
  >"$WORK/coordinator.out" 2>"$WORK/coordinator.log" &
pids+=($!)
URL=""
for _ in $(seq 1 100); do
  URL=$(head -n 1 "$WORK/coordinator.out" 2>/dev/null || true)
  [[ $URL == http* ]] && break
  sleep 0.1
done
[[ $URL == http* ]] || fail "the coordinator printed no URL"
COORDINATOR_METRICS=$(metrics_of "$WORK/coordinator.log") || fail "the coordinator logged no metrics address"
"$BIN" worker --coordinator "$URL" --threads 2 --name ci --metrics 127.0.0.1:0 2>"$WORK/worker.log" &
pids+=($!)
WORKER_METRICS=$(metrics_of "$WORK/worker.log") || fail "the worker logged no metrics address"
echo "python: coordinator $URL, metrics $COORDINATOR_METRICS and $WORKER_METRICS"

echo "== python: pytest clients/python/tests"
TRIVOLVE_TEST_COORDINATOR=$URL TRIVOLVE_TEST_METRICS=$COORDINATOR_METRICS,$WORKER_METRICS "$PY" -m pytest -q -p no:cacheprovider "$ROOT/clients/python/tests" \
  || fail "pytest failed"

echo "== python: clients/python/examples/submit.py"
"$PY" "$ROOT/clients/python/examples/submit.py" --coordinator "$URL" --generations 30 \
  -o "$WORK/out/best.json" --plot "$WORK/out/convergence.png" || fail "the example failed"
"$BIN" validate "$WORK/out/best.json" || fail "the example's BEST.json is not a valid mesh"
[[ -s $WORK/out/convergence.png ]] || fail "the example wrote no convergence plot"

echo "== python: Grafana dashboard and Prometheus config against the exported metrics"
"$PY" "$ROOT/deploy/grafana/check.py" --metrics "$COORDINATOR_METRICS" --metrics "$WORKER_METRICS" \
  || fail "deploy/grafana/check.py failed"

echo "python: client, in-process optimizer, tests, example and dashboard passed"
