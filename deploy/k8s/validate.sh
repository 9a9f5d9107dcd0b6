#!/usr/bin/env bash
# Checks deploy/k8s/*.yaml against the Kubernetes OpenAPI schemas, offline
# and strict (unknown fields are errors), with the PyPI package
# kubernetes-validate (installed into a private virtualenv when missing).
# Then checks what schemas cannot: selectors match their pod templates, the
# StatefulSet's serviceName and every Service selector name something here,
# and the only Secret referenced is the one create-secrets.sh makes. What it
# cannot check: that a cluster has the image, a default StorageClass, or
# admits the pods (kubectl apply --dry-run=server against a real one does).
set -euo pipefail
cd "$(dirname "$0")"
VERSION=1.37.0 # the kubernetes-validate release (its newest schema: Kubernetes 1.37)
KV=$(command -v kubernetes-validate || true)
if [[ -z $KV ]]; then
  VENV=${TRIVOLVE_KV_VENV:-"${XDG_CACHE_HOME:-$HOME/.cache}/trivolve/kubernetes-validate-$VERSION"}
  if [[ ! -x $VENV/bin/kubernetes-validate ]]; then
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install --quiet "kubernetes-validate==$VERSION"
  fi
  KV=$VENV/bin/kubernetes-validate
fi
"$KV" --strict --quiet -k 1.30.0 ./*.yaml
"$KV" --strict --quiet ./*.yaml
PY=$(dirname "$KV")/python
[[ -x $PY ]] || PY=python3
"$PY" - ./*.yaml <<'PYEOF'
import sys, yaml
docs = [d for f in sys.argv[1:] for d in yaml.safe_load_all(open(f)) if d]
errors = []
workloads = [d for d in docs if d["kind"] in ("Deployment", "StatefulSet")]
services = {d["metadata"]["name"]: d for d in docs if d["kind"] == "Service"}
for w in workloads:
    name = f'{w["kind"]}/{w["metadata"]["name"]}'
    labels = w["spec"]["template"]["metadata"]["labels"]
    for k, v in w["spec"]["selector"]["matchLabels"].items():
        if labels.get(k) != v:
            errors.append(f"{name}: selector {k}={v} does not match its pod template")
    if w["kind"] == "StatefulSet" and w["spec"]["serviceName"] not in services:
        errors.append(f'{name}: serviceName {w["spec"]["serviceName"]} is not a Service here')
    for vol in w["spec"]["template"]["spec"].get("volumes", []):
        secret = vol.get("secret", {}).get("secretName")
        if secret is not None and secret != "trivolve-tokens":
            errors.append(f"{name}: Secret {secret} is not made by create-secrets.sh")
for s_name, s in services.items():
    sel = s["spec"]["selector"]
    if not any(all(w["spec"]["template"]["metadata"]["labels"].get(k) == v for k, v in sel.items()) for w in workloads):
        errors.append(f"Service/{s_name}: its selector matches no pod template")
for e in errors:
    print("k8s:", e, file=sys.stderr)
sys.exit(1 if errors else 0)
PYEOF
echo "k8s: $(ls ./*.yaml | wc -l) manifests valid (strict schemas of Kubernetes 1.30 and 1.37, kubernetes-validate $("$KV" --version)); selectors, service and secret names consistent"
