#!/usr/bin/env bash
# The Slurm path for real: a one-node Slurm cluster on localhost (Debian's slurm-wlm + munge, no
# cgroups), deploy/slurm-array.sh submitting a 2-task array over 8 generated meshes and the
# dependent merge; passes when the merged summary lists every job exactly once, all succeeded.
#
#   MESHPREP_SLURM_TEST=1 tests/slurm/run_array_test.sh build/service/meshprep
#
# Exit 77 (ctest: skipped) unless MESHPREP_SLURM_TEST=1, or when not root (the daemons run as
# root and packages may need installing). Installs slurm-wlm and munge when missing. Uses its own
# ports, state folders and config; reuses a munged that already answers, else starts one and
# stops it again. Every wait has a deadline; the daemons it started are stopped on any exit.
set -euo pipefail

[[ ${MESHPREP_SLURM_TEST:-0} == 1 ]] || { echo "skipped: set MESHPREP_SLURM_TEST=1 to run the Slurm test"; exit 77; }
[[ $(id -u) == 0 ]] || { echo "skipped: the Slurm test needs root"; exit 77; }
BIN=$(readlink -f "${1:?usage: $0 path/to/meshprep}")
HERE=$(cd "$(dirname "$0")" && pwd)
SCRIPT="$HERE/../../deploy/slurm-array.sh"
T0=$(date +%s)

log() { echo "[slurm-test +$(($(date +%s) - T0))s] $*"; }
fail() { echo "[slurm-test] FAIL: $*" >&2; for f in "$WORK"/*.log "$WORK"/run/slurm-*.out; do [[ -f $f ]] && { echo "--- $f" >&2; tail -n 30 "$f" >&2; }; done; exit 1; }

# Waits up to $1 seconds for the command "${@:2}" to succeed.
wait_for() {
  local deadline=$(($(date +%s) + $1)); shift
  until "$@" > /dev/null 2>&1; do
    (($(date +%s) < deadline)) || return 1
    sleep 1
  done
}

if ! command -v slurmctld > /dev/null || ! command -v munged > /dev/null; then
  log "installing slurm-wlm and munge"
  export DEBIAN_FRONTEND=noninteractive
  timeout 600 apt-get update -qq
  timeout 900 apt-get install -y -qq --no-install-recommends slurm-wlm munge > /dev/null
fi

WORK=$(mktemp -d /tmp/meshprep_slurm.XXXXXX)
chmod 755 "$WORK"
STARTED_PIDS=()
cleanup() {
  local rc=$?
  if [[ -n ${SLURM_CONF:-} && -f ${SLURM_CONF} ]]; then scancel --quiet --user=root > /dev/null 2>&1 || true; fi
  for pidfile in "$WORK/slurmd.pid" "$WORK/slurmctld.pid"; do
    [[ -f $pidfile ]] && kill "$(cat "$pidfile")" 2> /dev/null || true
  done
  for pid in "${STARTED_PIDS[@]}"; do kill "$pid" 2> /dev/null || true; done
  sleep 1
  for pidfile in "$WORK/slurmd.pid" "$WORK/slurmctld.pid"; do
    [[ -f $pidfile ]] && kill -9 "$(cat "$pidfile")" 2> /dev/null || true
  done
  [[ $rc == 0 ]] && rm -rf "$WORK"
  [[ $rc == 0 ]] || echo "[slurm-test] left $WORK for inspection" >&2
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# --- munge: reuse a running one, else start one on the default socket (where Slurm looks).
if ! munge -n 2> /dev/null | unmunge > /dev/null 2>&1; then
  log "starting munged"
  if [[ ! -s /etc/munge/munge.key ]]; then
    mkdir -p /etc/munge
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
  fi
  chown munge:munge /etc/munge/munge.key 2> /dev/null || true
  chmod 0400 /etc/munge/munge.key
  mkdir -p /run/munge /var/lib/munge /var/log/munge
  chown munge:munge /run/munge /var/lib/munge /var/log/munge 2> /dev/null || true
  chmod 0755 /run/munge
  if id munge > /dev/null 2>&1; then
    runuser -u munge -- munged --pid-file=/run/munge/munged.pid --log-file="$WORK/munged.log" 2>> "$WORK/munged.log" ||
      munged --force --pid-file=/run/munge/munged.pid --log-file="$WORK/munged.log"
  else
    munged --force --pid-file=/run/munge/munged.pid --log-file="$WORK/munged.log"
  fi
  wait_for 20 test -s /run/munge/munged.pid || fail "munged did not start"
  STARTED_PIDS+=("$(cat /run/munge/munged.pid)")
  wait_for 20 bash -c 'munge -n | unmunge' || fail "munge does not answer"
fi

# --- a one-node cluster on localhost.
NODE=$(hostname -s)
CPUS=$(nproc)
PORT_BASE=$((20000 + RANDOM % 20000))
mkdir -p "$WORK/ctld" "$WORK/spool" "$WORK/run"
cat > "$WORK/slurm.conf" << EOF
ClusterName=meshpreptest
SlurmctldHost=$NODE(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$PORT_BASE
SlurmdPort=$((PORT_BASE + 1))
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$WORK/ctld
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/slurmctld.log
SlurmdLogFile=$WORK/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
MinJobAge=600
SlurmdTimeout=60
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$CPUS State=UNKNOWN
PartitionName=test Nodes=$NODE Default=YES MaxTime=30 State=UP
EOF
export SLURM_CONF="$WORK/slurm.conf"
log "starting slurmctld and slurmd (node $NODE, $CPUS CPUs, ports $PORT_BASE-$((PORT_BASE + 1)))"
slurmctld -f "$SLURM_CONF" -c -i || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" -N "$NODE" || fail "slurmd did not start"
wait_for 60 bash -c "sinfo -h -N -o '%t' | grep -Eq '^(idle|mix|alloc)'" || fail "the node did not come up: $(sinfo -N 2>&1)"
log "cluster up: $(sinfo -h -N -o '%N %t %c')"

# --- a small dataset: 8 boxes of different proportions as OFF files, a template job.
mkdir -p "$WORK/data/bodies"
for i in 0 1 2 3 4 5 6 7; do
  awk -v L=$((i + 1)) 'BEGIN {
    print "OFF"; print "8 12 0"
    for (v = 0; v < 8; v++) printf "%g %g %g\n", (v % 2) * L, int(v / 2) % 2, int(v / 4)
    print "3 0 2 1"; print "3 1 2 3"; print "3 4 5 6"; print "3 5 7 6"; print "3 0 1 4"; print "3 1 5 4"
    print "3 2 6 3"; print "3 3 6 7"; print "3 0 4 2"; print "3 2 4 6"; print "3 1 3 5"; print "3 3 7 5" }' \
    > "$WORK/data/bodies/body$i.off"
done
cat > "$WORK/data/cfd.json" << 'EOF'
{"version": 1, "name": "cfd", "input": "x.off", "stages": [{"type": "clean"}],
 "output": {"mesh": "{name}.stl", "report": "{name}.report.json"}, "gates": {"closed": true}}
EOF

# --- submit the array and the merge with the deploy script, wait for the merge.
ROOT="$WORK/run"
submitted=$(cd "$WORK" && MESHPREP_BIN="$BIN" MESHPREP_TEMPLATE="$WORK/data/cfd.json" \
  MESHPREP_INPUTS="$WORK/data/bodies/*.off" MESHPREP_ROOT="$ROOT" MESHPREP_SHARDS=2 \
  MESHPREP_MEMORY_LIMIT_MB=2048 MESHPREP_TIMEOUT_S=120 MESHPREP_SBATCH_ARGS="--cpus-per-task=1 --time=10" \
  bash "$SCRIPT" submit) || fail "submission failed: $submitted"
ARRAY=$(awk '$1 == "array" {print $2}' <<< "$submitted")
MERGE=$(awk '$1 == "merge" {print $2}' <<< "$submitted")
[[ -n $ARRAY && -n $MERGE ]] || fail "unexpected submit output: $submitted"
log "submitted array $ARRAY, merge $MERGE"
job_state() { scontrol show job "$1" 2> /dev/null | grep -o 'JobState=[A-Z_]*' | head -1 | cut -d= -f2; }
merge_done() { case $(job_state "$MERGE") in COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY) return 0 ;; *) return 1 ;; esac; }
wait_for 300 merge_done || fail "the merge job did not finish in 300 s (state $(job_state "$MERGE"); queue: $(squeue 2>&1))"
log "merge job $(job_state "$MERGE"); array tasks: $(scontrol show job "$ARRAY" | grep -o 'JobState=[A-Z_]*' | sort | uniq -c | tr -s ' \n' ' ')"
[[ $(job_state "$MERGE") == COMPLETED ]] || fail "the merge job ended $(job_state "$MERGE")"

# --- the checks: each shard ran its share, the merged summary lists every body once.
python3 - "$ROOT" << 'EOF' || fail "summary check"
import json, sys, pathlib
root = pathlib.Path(sys.argv[1])
shards = [[json.loads(l) for l in (root / f"shard-{i}/summary.jsonl").read_text().splitlines() if l] for i in range(2)]
merged = [json.loads(l) for l in (root / "merged/summary.jsonl").read_text().splitlines() if l]
names = [r["name"] for r in merged]
expected = sorted(f"body{i}" for i in range(8))
assert sorted(names) == expected, f"merged names {names}"
assert sorted(r["name"] for s in shards for r in s) == expected, "shards do not partition the bodies"
assert all(r["shard"] == i for i, s in enumerate(shards) for r in s), "a row names the wrong shard"
bad = [r for r in merged if r["status"] != "succeeded"]
assert not bad, f"not succeeded: {bad}"
assert all(r["faces_in"] == 12 and r["closed"] for r in merged), "unexpected metrics"
print(f"[slurm-test] shards {len(shards[0])} + {len(shards[1])} jobs, merged {len(merged)}: every body once")
EOF
grep -q 'class="job ' "$ROOT/merged/dashboard.html" || fail "no dashboard"
log "PASS"
