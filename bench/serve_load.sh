#!/usr/bin/env bash
# Load figures of `meshprep serve` on this machine: p95 latency of POST /v1/jobs (submit) from
# C concurrent clients x N requests each, and throughput in small jobs per minute (submit of all
# jobs to the last one finished). Usage:
#   bench/serve_load.sh [BUILD_DIR] [CLIENTS=8] [REQUESTS_PER_CLIENT=25] [WORKERS=2]
# Needs curl. Starts its own server on a free loopback port in a temp state dir.
set -euo pipefail
BUILD=${1:-build-serve}
CLIENTS=${2:-8}
PER_CLIENT=${3:-25}
WORKERS=${4:-2}
BIN=$(realpath "$BUILD/service/meshprep")
TMP=$(mktemp -d /tmp/meshprep_serve_load.XXXXXX)
SERVER_PID=""
cleanup() { [[ -n "$SERVER_PID" ]] && kill "$SERVER_PID" 2>/dev/null && wait "$SERVER_PID" 2>/dev/null; rm -rf "$TMP"; }
trap cleanup EXIT

mkdir -p "$TMP/data" "$TMP/state"
head -c 24 /dev/urandom | od -An -tx1 | tr -d ' \n' >"$TMP/token"
chmod 600 "$TMP/token"
TOKEN=$(cat "$TMP/token")
# The small job: the bundled bracket example (clean + quality report + 3 outputs).
cp "$(dirname "$0")/../examples/bracket.stl" "$TMP/data/part.stl"
JOB='{"version": 1, "name": "load", "input": "part.stl", "stages": [{"type": "clean"}],
      "output": {"mesh": "out/part.stl", "report": "out/report.json", "html": "out/report.html"}}'

ROOT_FLAG=""; [[ $(id -u) -eq 0 ]] && ROOT_FLAG="--allow-root"
"$BIN" serve --port 0 --data-root "$TMP/data" --state-dir "$TMP/state" --token-file "$TMP/token" \
  --workers "$WORKERS" --max-queue 100000 --log-level warn $ROOT_FLAG >"$TMP/server.out" 2>&1 &
SERVER_PID=$!
for _ in $(seq 100); do grep -q listening "$TMP/server.out" && break; sleep 0.1; done
URL=$(sed -n 's/.*"listening":"\([^"]*\)".*/\1/p' "$TMP/server.out" | head -1)
[[ -n "$URL" ]] || { cat "$TMP/server.out"; exit 1; }

TOTAL=$((CLIENTS * PER_CLIENT))
echo "server $URL, $WORKERS workers; $CLIENTS clients x $PER_CLIENT submits = $TOTAL jobs" >&2
client() {
  for _ in $(seq "$PER_CLIENT"); do
    curl -s -o /dev/null -w '%{http_code} %{time_total}\n' -H "Authorization: Bearer $TOKEN" \
      -H 'Content-Type: application/json' --data-binary "$JOB" "$URL/v1/jobs"
  done
}
export -f client; export PER_CLIENT TOKEN JOB URL
T0=$(date +%s.%N)
seq "$CLIENTS" | xargs -P "$CLIENTS" -I{} bash -c client >"$TMP/latency.txt"
T_SUBMIT=$(date +%s.%N)
ACCEPTED=$(grep -c '^202 ' "$TMP/latency.txt" || true)
# Wait for the queue to drain (bounded: 30 minutes).
for _ in $(seq 18000); do
  M=$(curl -s "$URL/metrics")
  DONE=$(awk '/^meshprep_jobs\{state="(succeeded|gates_failed|failed|cancelled)"\}/ {s+=$2} END {print s+0}' <<<"$M")
  [[ "$DONE" -ge "$ACCEPTED" ]] && break
  sleep 0.1
done
T_DONE=$(date +%s.%N)
SUCCEEDED=$(awk '/^meshprep_jobs\{state="succeeded"\}/ {print $2}' <<<"$M")
sort -k2 -g "$TMP/latency.txt" | awk -v n="$TOTAL" -v t0="$T0" -v ts="$T_SUBMIT" -v td="$T_DONE" \
  -v acc="$ACCEPTED" -v ok="$SUCCEEDED" '
  { lat[NR] = $2 * 1000; sum += $2 * 1000 }
  END {
    p50 = lat[int(0.50 * NR + 0.5)]; p95 = lat[int(0.95 * NR + 0.5)]; p99 = lat[int(0.99 * NR + 0.5)]
    printf "{\"requests\": %d, \"accepted\": %d, \"succeeded\": %d,\n", n, acc, ok
    printf " \"submit_latency_ms\": {\"mean\": %.2f, \"p50\": %.2f, \"p95\": %.2f, \"p99\": %.2f, \"max\": %.2f},\n", sum / NR, p50, p95, p99, lat[NR]
    printf " \"submit_rate_per_s\": %.1f, \"jobs_per_minute\": %.1f, \"wall_s\": %.2f}\n", n / (ts - t0), 60 * ok / (td - t0), td - t0
  }'
