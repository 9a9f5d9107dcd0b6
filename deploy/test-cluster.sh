#!/usr/bin/env bash
# The cluster under real container failures, end to end (Docker needed):
#
#  1. builds the image (deploy/build-image.sh) and starts deploy/docker-compose.yml
#     with 3 workers, short heartbeat timeout and epoch deadline, its own tokens;
#  2. submits a job with the host's `trivolve` client;
#  3. `docker kill`s one worker mid-run, `docker pause`s another until the
#     coordinator drops it, and restarts the coordinator container;
#  4. checks the job's BEST.json is byte-identical to `trivolve optimize -o`
#     run here with the same points, options and seed, and that the
#     containers' HEALTHCHECKs (`trivolve health`) report healthy;
#  5. submits a second job, cuts a worker holding islands off the network
#     (`docker network disconnect`) and checks its islands move to the others
#     and the job goes on (the coordinator's metrics show islands per worker);
#  6. tears everything down (always, also on failure): containers, network,
#     volume, image, temporary files.
#
# Prints a summary (phase timings, result checksum) at the end. Exits non-zero
# with a message at the first thing that is not as expected.
set -euo pipefail
cd "$(dirname "$0")/.."

START=$(date +%s)
TARGET_DIR=${CARGO_TARGET_DIR:-target}
T="$TARGET_DIR/release/trivolve"
PROJECT="trivolvetest$$" # letters and digits only: compose v1 strips the rest
IMAGE="trivolve:cluster-test-$$"
WORK=$(mktemp -d "${TMPDIR:-/tmp}/trivolve-cluster-test.XXXXXX")
COMPOSE_FILE=deploy/docker-compose.yml
if docker compose version >/dev/null 2>&1; then
  COMPOSE=(docker compose)
elif command -v docker-compose >/dev/null 2>&1; then
  COMPOSE=(docker-compose)
else
  echo "test-cluster: neither 'docker compose' nor docker-compose is installed" >&2
  exit 1
fi
compose() { "${COMPOSE[@]}" -f "$COMPOSE_FILE" -p "$PROJECT" "$@"; }

export TRIVOLVE_IMAGE="$IMAGE"
export TRIVOLVE_SECRETS_DIR="$WORK/secrets"
export TRIVOLVE_PORT=0 TRIVOLVE_METRICS_PORT=0 # any free host ports, read back below
# The deadline, not the heartbeats, is what must notice a paused worker.
export TRIVOLVE_HEARTBEAT_TIMEOUT=30
export TRIVOLVE_EPOCH_DEADLINE=2
export TRIVOLVE_WORKER_THREADS=1

SUMMARY=()
PHASE_START=$START
phase() { # name: records the time since the previous phase ended
  local now
  now=$(date +%s)
  SUMMARY+=("$(printf '%-66s %4ss' "$1" $((now - PHASE_START)))")
  PHASE_START=$now
  echo "test-cluster: $1 ($((now - START))s)"
}

fail() {
  echo "test-cluster: FAILED: $*" >&2
  exit 1
}

teardown() {
  local rc=$?
  set +e
  if [[ $rc != 0 ]]; then
    echo "test-cluster: the coordinator's last log lines:" >&2
    compose logs --no-color --tail 30 coordinator >&2 2>/dev/null
  fi
  # A paused container cannot be stopped.
  for c in $(compose ps -q 2>/dev/null); do
    docker unpause "$c" >/dev/null 2>&1
  done
  compose down -v --remove-orphans --timeout 5 >/dev/null 2>&1
  docker image rm -f "$IMAGE" >/dev/null 2>&1
  rm -rf "$WORK"
  local left
  left=$(docker ps -aq --filter "label=com.docker.compose.project=$PROJECT")
  if [[ -n $left ]]; then
    echo "test-cluster: containers left behind: $left" >&2
    rc=1
  fi
  exit $rc
}
trap teardown EXIT

fetch() { # URL: the body, or nothing
  if command -v curl >/dev/null 2>&1; then
    curl -fsS --max-time 5 "$1" 2>/dev/null || true
  else
    wget -qO- --timeout=5 "$1" 2>/dev/null || true
  fi
}

# wait_for DESCRIPTION SECONDS COMMAND...: polls once a second.
wait_for() {
  local what=$1 limit=$2
  shift 2
  local deadline=$(($(date +%s) + limit))
  until "$@"; do
    (($(date +%s) < deadline)) || fail "timed out after ${limit}s waiting for $what"
    sleep 1
  done
}

host_port() { # SERVICE PORT: the host port published for it
  compose port "$1" "$2" | tail -n 1 | sed 's/.*://'
}

endpoints() {
  PORT=$(host_port coordinator 7070)
  MPORT=$(host_port coordinator 9100)
  [[ -n $PORT && -n $MPORT ]] || fail "the coordinator publishes no ports"
  export TRIVOLVE_COORDINATOR="http://127.0.0.1:$PORT"
  METRICS="http://127.0.0.1:$MPORT/metrics"
}

metric() { # NAME{LABELS}: its value now (empty if absent)
  fetch "$METRICS" | awk -v k="$1" '$1 == k { print $2 }'
}

metric_at_least() { # NAME MIN
  local v
  v=$(metric "$1")
  [[ -n $v ]] && awk -v v="$v" -v m="$2" 'BEGIN { exit !(v >= m) }'
}

lost_why() { # CONTAINER: why the coordinator said it lost the worker in it, last time
  compose logs --no-color coordinator 2>/dev/null | grep '"worker lost"' | grep "\"name\":\"${1:0:12}\"" |
    sed -n 's/.*"why":"\([^"]*\)".*/\1/p' | tail -n 1 || true
}

coordinator_serving() { "$T" health --grpc "$TRIVOLVE_COORDINATOR" --timeout 2 >/dev/null 2>&1; }

job_field() { # JOB COLUMN (2: state, 3: epoch) from `trivolve jobs`
  "$T" jobs 2>/dev/null | awk -v j="$1" -v c="$2" '$1 == j { print $c }'
}

healthy() { # CONTAINER: the image's HEALTHCHECK (`trivolve health`) says so
  [[ $(docker inspect -f '{{if .State.Health}}{{.State.Health.Status}}{{end}}' "$1") == healthy ]]
}

job_state_is() { [[ $(job_field "$1" 2) == "$2" ]]; }

job_epoch_at_least() {
  local e
  e=$(job_field "$1" 3)
  [[ -n $e ]] && ((e >= $2))
}

must_be_running() { # JOB WHEN
  local s
  s=$(job_field "$1" 2)
  [[ $s == running ]] || fail "$1 is '$s' $2; the job must still be running (make it longer)"
}

# ---- 1. image and cluster
bash deploy/build-image.sh "$IMAGE" 2>&1 | sed 's/^/  /'
[[ -x $T ]] || fail "$T was not built"
IMAGE_SIZE=$(docker image ls "$IMAGE" --format '{{.Size}}')
phase "image built ($IMAGE_SIZE)"

TRIVOLVE_SECRETS_DIR="$WORK/secrets" bash deploy/gen-secrets.sh >/dev/null
TRIVOLVE_TOKEN=$(cat "$WORK/secrets/client.token")
export TRIVOLVE_TOKEN
compose up -d --scale worker=3 >/dev/null 2>&1 || fail "docker compose up failed: $(compose up -d --scale worker=3 2>&1 | tail -n 3)"
endpoints
wait_for "the coordinator to serve" 60 coordinator_serving
wait_for "3 workers to attach" 60 metric_at_least trivolve_coordinator_workers_connected 3
mapfile -t WORKERS < <(compose ps -q worker)
((${#WORKERS[@]} == 3)) || fail "expected 3 worker containers, found ${#WORKERS[@]}"
phase "cluster up (coordinator + 3 workers)"

# A job of a few dozen epochs: long enough for the failures below, whatever the machine.
BASE=(--objective "0.6*mw + 0.4*mamis" --islands 6 --population 16 --migration-interval 10 --migrants 2)
FLAGS=("${BASE[@]}" --generations 2000 --seed 11)
"$T" generate --dist uniform -n 800 --seed 3 -o "$WORK/points.txt"
JOB=$("$T" submit "$WORK/points.txt" "${FLAGS[@]}" --name chaos -q | tail -n 1)
[[ $JOB == job-* ]] || fail "submit printed no job id: $JOB"
wait_for "$JOB to pass epoch 3" 120 job_epoch_at_least "$JOB" 3
phase "$JOB submitted and running"

# ---- 2. failures mid-run
must_be_running "$JOB" "before the kill"
docker kill "${WORKERS[0]}" >/dev/null
wait_for "the coordinator to drop the killed worker" 60 metric_at_least trivolve_coordinator_workers_lost_total 1
phase "worker 1 killed, its islands moved"

must_be_running "$JOB" "before the pause"
docker pause "${WORKERS[1]}" >/dev/null
wait_for "the coordinator to drop the paused worker (epoch deadline ${TRIVOLVE_EPOCH_DEADLINE}s)" 90 \
  metric_at_least trivolve_coordinator_workers_lost_total 2
docker unpause "${WORKERS[1]}" >/dev/null
phase "worker 2 paused, dropped: $(lost_why "${WORKERS[1]}")"

must_be_running "$JOB" "before the coordinator restart"
BEFORE=$(job_field "$JOB" 3)
compose restart -t 10 coordinator >/dev/null 2>&1
endpoints
wait_for "the restarted coordinator to serve" 60 coordinator_serving
wait_for "$JOB to resume after the restart" 120 job_epoch_at_least "$JOB" $((BEFORE + 1))
phase "coordinator restarted, $JOB resumed at epoch $BEFORE"

wait_for "$JOB to succeed" 420 job_state_is "$JOB" succeeded
phase "$JOB succeeded"

"$T" result "$JOB" -o "$WORK/cluster.json" >/dev/null
"$T" optimize "$WORK/points.txt" "${FLAGS[@]}" -o "$WORK/local.json" -q
cmp -s "$WORK/cluster.json" "$WORK/local.json" || fail "the cluster's BEST.json differs from trivolve optimize's"
SUM=$(sha256sum "$WORK/cluster.json" | cut -c1-16)
phase "result byte-identical to trivolve optimize"
wait_for "the coordinator container to report healthy" 60 healthy "$(compose ps -q coordinator)"
wait_for "a worker container to report healthy" 60 healthy "${WORKERS[2]}"

# ---- 3. a worker cut off the network: its islands move
JOB2=$("$T" submit "$WORK/points.txt" "${BASE[@]}" --generations 100000 --seed 12 --name partition -q | tail -n 1)
wait_for "$JOB2 to run on every attached worker" 120 job_epoch_at_least "$JOB2" 1
islands_of() { # CONTAINER: islands the coordinator has assigned to it (its host name is the short id)
  fetch "$METRICS" | awk -v w="worker=\"${1:0:12}\"" 'index($1, "trivolve_coordinator_worker_islands{") == 1 && index($1, w) { n += $2 } END { print n + 0 }'
}
VICTIM=""
for c in "${WORKERS[@]:1}"; do
  if (($(islands_of "$c") > 0)); then
    VICTIM=$c
    break
  fi
done
[[ -n $VICTIM ]] || fail "no attached worker holds islands of $JOB2"
MOVED=$(islands_of "$VICTIM")
NETWORK="${PROJECT}_cluster"
docker network disconnect "$NETWORK" "$VICTIM"
victim_gone() { (($(islands_of "$VICTIM") == 0)) && metric_at_least trivolve_coordinator_islands_running 6; }
wait_for "the islands of the disconnected worker to move" 90 victim_gone
WHY=$(lost_why "$VICTIM")
E=$(job_field "$JOB2" 3)
wait_for "$JOB2 to go on without it" 120 job_epoch_at_least "$JOB2" $((E + 2))
"$T" cancel "$JOB2" >/dev/null
phase "worker cut off, its $MOVED islands moved: $WHY"

TOTAL=$(($(date +%s) - START))
echo
echo "== cluster test summary"
printf '%s\n' "${SUMMARY[@]}"
echo "image               $IMAGE_SIZE"
echo "result sha256       $SUM... ($JOB, byte-identical to trivolve optimize)"
echo "total               ${TOTAL}s"
