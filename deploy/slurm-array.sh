#!/usr/bin/env bash
# A nightly meshprep batch on a Slurm cluster: an array of N tasks, task i running
# `meshprep batch --shard i/N` into ROOT/shard-i, then a dependent job that merges the shard
# summaries into ROOT/merged (summary.jsonl, summary.csv, dashboard.html).
#
# Submit both from a login node (ROOT must be on a filesystem every node sees):
#   MESHPREP_TEMPLATE=/proj/cfd.json MESHPREP_INPUTS='/proj/bodies/*.stl.gz' \
#   MESHPREP_ROOT=/proj/nightly MESHPREP_SHARDS=8 deploy/slurm-array.sh submit
# It prints the two job ids ("array <id>" and "merge <id>"). Re-submitting into the same ROOT
# skips every body whose spec, input bytes and meshprep version are unchanged, and the merged
# dashboard compares against the previous night (ROOT/merged/summary.prev.jsonl).
#
# Settings (environment; sbatch passes it on to the tasks):
#   MESHPREP_BIN            meshprep binary (default: meshprep on PATH)
#   MESHPREP_TEMPLATE       template job spec            (or MESHPREP_MANIFEST / MESHPREP_JOBS_DIR)
#   MESHPREP_INPUTS         glob of meshes for the template (quoted: the batch expands it)
#   MESHPREP_ROOT           output root of the whole run (required)
#   MESHPREP_SHARDS         number of array tasks N (default 4)
#   MESHPREP_MEMORY_LIMIT_MB, MESHPREP_TIMEOUT_S   per-job limits (default 6144 MiB, 3600 s)
#   MESHPREP_SBATCH_ARGS    extra sbatch options for both jobs (partition, account ...)
# Each task runs SLURM_CPUS_PER_TASK jobs in parallel (default 2).
#
# Exit status of a task: 0 when its batch ran to its end (job failures are in the summary, not
# in the task state, so one bad body does not make Slurm retry a shard), 1 otherwise. The merge
# task fails if a shard did not complete.
#SBATCH --job-name=meshprep
#SBATCH --cpus-per-task=2
#SBATCH --time=08:00:00
#SBATCH --output=slurm-meshprep-%A_%a.out
set -euo pipefail

BIN=${MESHPREP_BIN:-meshprep}
SHARDS=${MESHPREP_SHARDS:-4}
ROOT=${MESHPREP_ROOT:?set MESHPREP_ROOT to the output root of the run}

sources() {
  if [[ -n ${MESHPREP_TEMPLATE:-} ]]; then
    printf '%s\0' --template "$MESHPREP_TEMPLATE" --inputs "${MESHPREP_INPUTS:?MESHPREP_TEMPLATE needs MESHPREP_INPUTS}"
  elif [[ -n ${MESHPREP_MANIFEST:-} ]]; then
    printf '%s\0' --manifest "$MESHPREP_MANIFEST"
  elif [[ -n ${MESHPREP_JOBS_DIR:-} ]]; then
    printf '%s\0' --jobs-dir "$MESHPREP_JOBS_DIR"
  else
    echo "slurm-array.sh: set MESHPREP_TEMPLATE+MESHPREP_INPUTS, MESHPREP_MANIFEST or MESHPREP_JOBS_DIR" >&2
    exit 2
  fi
}

batch_completed() { grep -q '"state": "complete"' "$1/batch.json" 2>/dev/null; }

run_shard() {
  local i=${SLURM_ARRAY_TASK_ID:?not an array task} out="$ROOT/shard-${SLURM_ARRAY_TASK_ID}" args=()
  mapfile -d '' args < <(sources)
  mkdir -p "$out"
  # Job failures end up in the summary; the batch's exit code is informational here.
  "$BIN" batch "${args[@]}" --output-dir "$out" --shard "$i/$SHARDS" --jobs "${SLURM_CPUS_PER_TASK:-2}" \
    --memory-limit-mb "${MESHPREP_MEMORY_LIMIT_MB:-6144}" --timeout-s "${MESHPREP_TIMEOUT_S:-3600}" || true
  batch_completed "$out" || { echo "shard $i/$SHARDS did not complete (see $out/batch.json)" >&2; exit 1; }
}

run_merge() {
  local dirs=() i
  for ((i = 0; i < SHARDS; i++)); do
    batch_completed "$ROOT/shard-$i" || { echo "shard $i/$SHARDS did not complete: merging what exists" >&2; }
    [[ -f $ROOT/shard-$i/summary.jsonl ]] && dirs+=("$ROOT/shard-$i")
  done
  ((${#dirs[@]})) || { echo "no shard summaries under $ROOT" >&2; exit 1; }
  "$BIN" batch --merge "${dirs[@]}" --output-dir "$ROOT/merged" || true
  [[ -f $ROOT/merged/summary.jsonl ]] || exit 1
  ((${#dirs[@]} == SHARDS)) || exit 1
  for d in "${dirs[@]}"; do batch_completed "$d" || exit 1; done
}

submit() {
  local self extra=() array_id merge_id
  self=$(readlink -f "${BASH_SOURCE[0]}")
  read -r -a extra <<< "${MESHPREP_SBATCH_ARGS:-}"
  sources > /dev/null  # fail now, not on the cluster, when no job source is set
  mkdir -p "$ROOT"
  array_id=$(sbatch --parsable "${extra[@]}" --array="0-$((SHARDS - 1))" --output="$ROOT/slurm-%A_%a.out" \
    "$self" shard)
  array_id=${array_id%%;*}
  merge_id=$(sbatch --parsable "${extra[@]}" --dependency="afterany:$array_id" --cpus-per-task=1 \
    --job-name=meshprep-merge --output="$ROOT/slurm-merge-%j.out" "$self" merge)
  merge_id=${merge_id%%;*}
  echo "array $array_id"
  echo "merge $merge_id"
}

case ${1:-} in
  submit) submit ;;
  shard) run_shard ;;
  merge) run_merge ;;
  *) echo "usage: $0 submit | shard | merge   (see the header of this script)" >&2; exit 2 ;;
esac
