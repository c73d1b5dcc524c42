#!/usr/bin/env bash
# Runs a spacearm study on Kubernetes: applies the Indexed Job
# (study-job.yaml), waits until every index has completed, then applies the
# merge Job (merge-job.yaml) and waits for it. The result is /study/merged on
# the claim `spacearm-study`. Edit the manifests' env values first.
#
# Usage: [KUBECTL=kubectl] [TIMEOUT=24h] deploy/k8s/run.sh [kubectl options, e.g. -n NAMESPACE]
set -euo pipefail

KUBECTL=${KUBECTL:-kubectl}   # the kubectl command
TIMEOUT=${TIMEOUT:-24h}       # longest wait for the study, then for the merge

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
"$KUBECTL" "$@" apply -f "$here/study-job.yaml"
"$KUBECTL" "$@" wait --for=condition=complete --timeout="$TIMEOUT" job/spacearm-study
"$KUBECTL" "$@" apply -f "$here/merge-job.yaml"
"$KUBECTL" "$@" wait --for=condition=complete --timeout="$TIMEOUT" job/spacearm-merge
echo "merged: /study/merged on the volume claim spacearm-study"
