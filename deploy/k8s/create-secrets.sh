#!/usr/bin/env bash
# Creates (or replaces) the Secret `trivolve-tokens` that deploy/k8s/*.yaml
# mount, from the token files deploy/gen-secrets.sh writes (generated first
# if missing). No token is ever written into a manifest.
#
#   deploy/k8s/create-secrets.sh [kubectl flags, e.g. -n trivolve]
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
DIR=${TRIVOLVE_SECRETS_DIR:-"$HERE/../secrets"}
if [[ ! -s $DIR/client.token || ! -s $DIR/worker.token ]]; then
  TRIVOLVE_SECRETS_DIR="$DIR" bash "$HERE/../gen-secrets.sh"
fi
kubectl "$@" create secret generic trivolve-tokens \
  --from-file=client.token="$DIR/client.token" \
  --from-file=worker.token="$DIR/worker.token" \
  --dry-run=client -o yaml | kubectl "$@" apply -f -
