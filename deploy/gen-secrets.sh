#!/usr/bin/env bash
# Generates the cluster's bearer tokens for docker-compose into deploy/secrets/
# (git-ignored; never commit it):
#   client.token  what `trivolve submit/watch/result/cancel/jobs --token-file` present
#   worker.token  what `trivolve worker --token-file` presents
# The coordinator reads the same files as its lists (--client-tokens,
# --worker-tokens: one token per line). Existing tokens are kept unless
# --force is given.
set -euo pipefail
DIR=${TRIVOLVE_SECRETS_DIR:-"$(cd "$(dirname "$0")" && pwd)/secrets"}
FORCE=0
[[ ${1:-} == --force ]] && FORCE=1

umask 077
mkdir -p "$DIR"
chmod 700 "$DIR"
for name in client worker; do
  f="$DIR/$name.token"
  if [[ -s $f && $FORCE == 0 ]]; then
    echo "gen-secrets: keeping $f"
    continue
  fi
  # 32 random bytes as hex: printable ASCII, fits a header.
  od -An -N32 -tx1 /dev/urandom | tr -d ' \n' >"$f.tmp"
  echo >>"$f.tmp"
  # Readable by the containers' non-root user (compose mounts the file
  # itself); the directory stays private to the owner.
  chmod 644 "$f.tmp"
  mv "$f.tmp" "$f"
  echo "gen-secrets: wrote $f"
done
