#!/usr/bin/env bash
# Builds the `trivolve` container image without pulling anything: a release
# build of the binary, the shared libraries it loads (read from `ldd` and the
# ELF interpreter of this very binary, so nothing is hard-coded), passwd and
# group entries for a non-root user, and a Dockerfile `FROM scratch`.
#
#   deploy/build-image.sh [TAG]        (default tag: trivolve:dev; env IMAGE overrides too)
#
# Env: CARGO_TARGET_DIR (where cargo builds), KEEP_CONTEXT=1 (keep the build
# context and print its path), SKIP_CARGO=1 (use the binary already built).
set -euo pipefail
cd "$(dirname "$0")/.."

TAG=${1:-${IMAGE:-trivolve:dev}}
TARGET_DIR=${CARGO_TARGET_DIR:-target}
UID_GID=10001

die() { echo "build-image: $*" >&2; exit 1; }
for tool in docker ldd readelf strip; do
  command -v "$tool" >/dev/null 2>&1 || die "$tool is required"
done

if [[ ${SKIP_CARGO:-0} != 1 ]]; then
  cargo build --release --locked -p trivolve-cli
fi
BIN="$TARGET_DIR/release/trivolve"
[[ -x $BIN ]] || die "$BIN not found (build it, or unset SKIP_CARGO)"

CTX=$(mktemp -d "${TMPDIR:-/tmp}/trivolve-image.XXXXXX")
if [[ ${KEEP_CONTEXT:-0} == 1 ]]; then
  echo "build-image: context kept in $CTX" >&2
else
  trap 'rm -rf "$CTX"' EXIT
fi
ROOT="$CTX/rootfs"
mkdir -p "$ROOT/usr/local/bin" "$ROOT/etc" "$ROOT/tmp" "$CTX/data"
chmod 1777 "$ROOT/tmp" # SQLite may want a temporary directory

# The debug info of the release profile stays on the build machine.
strip --strip-debug -o "$ROOT/usr/local/bin/trivolve" "$BIN"

# The dynamic loader named in the binary, then every library ldd resolves.
INTERP=$(readelf -l "$BIN" | sed -n 's/.*\[Requesting program interpreter: \(.*\)\]/\1/p')
[[ -n $INTERP ]] || die "$BIN names no ELF interpreter (a static binary needs no libraries: drop this step)"
LIBS=("$INTERP")
while read -r lib; do
  LIBS+=("$lib")
done < <(ldd "$BIN" | awk '$2 == "=>" && $3 ~ /^\// { print $3 }')
if ldd "$BIN" | grep -q 'not found'; then
  die "ldd cannot resolve every library: $(ldd "$BIN" | grep 'not found' | tr '\n' ' ')"
fi
for lib in "${LIBS[@]}"; do
  mkdir -p "$ROOT$(dirname "$lib")"
  cp -L "$lib" "$ROOT$lib" # the file itself, under the name the binary asks for
done

cat >"$ROOT/etc/passwd" <<EOF
trivolve:x:$UID_GID:$UID_GID:trivolve:/data:/nonexistent
EOF
cat >"$ROOT/etc/group" <<EOF
trivolve:x:$UID_GID:
EOF
# glibc's resolver: /etc/hosts first, then DNS (compose and Kubernetes service names).
echo 'hosts: files dns' >"$ROOT/etc/nsswitch.conf"

cat >"$CTX/Dockerfile" <<EOF
FROM scratch
COPY rootfs/ /
COPY --chown=$UID_GID:$UID_GID data/ /data/
USER $UID_GID:$UID_GID
WORKDIR /data
EXPOSE 7070 9100
# What it checks comes from the environment: TRIVOLVE_HEALTH_GRPC (a
# coordinator) or TRIVOLVE_HEALTH_HTTP (a worker's /healthz); see README.
HEALTHCHECK --interval=10s --timeout=6s --start-period=10s --retries=3 CMD ["/usr/local/bin/trivolve", "health"]
ENTRYPOINT ["/usr/local/bin/trivolve"]
CMD ["--help"]
EOF

# Without the buildx plugin the classic builder is the one that works (it needs no image either).
if ! docker buildx version >/dev/null 2>&1; then
  export DOCKER_BUILDKIT=0
fi
echo "build-image: $(printf '%s ' "${LIBS[@]}")" >&2
docker build --quiet -t "$TAG" "$CTX" >/dev/null
# The loader must find the libraries in the image: run the binary once.
docker run --rm "$TAG" --version >/dev/null || die "the image does not run"
docker image ls "$TAG" --format 'build-image: {{.Repository}}:{{.Tag}} {{.Size}}' >&2
