#!/usr/bin/env bash
# Container smoke test (#19): builds docker/Dockerfile with podman from the committed tree and
# checks the image. Needs root on a Debian 12 host with apt; no image registry is needed.
#   sudo bash docker/test.sh
# 1. installs podman, debootstrap and runc if missing;
# 2. makes the base image localhost/debian:bookworm with debootstrap (minbase) from the Debian
#    mirror apt already uses, unless it exists (kept between runs: a second run reuses it);
# 3. builds localhost/meshprep:test from `git archive HEAD` (what the branch holds, not the
#    working tree's uncommitted edits), with the base pinned by its image ID;
# 4. `meshprep run` on the bundled bracket example as the image's non-root user, read-only root
#    file system, outputs in a mounted folder; the report must say "succeeded";
# 5. `serve` with the image's default command (token mounted at /run/secrets/meshprep_token),
#    waits for the HEALTHCHECK, checks /healthz and the token check on the published port,
#    `meshprep submit --wait` of the same example, then stops (SIGTERM) and removes it.
# Exits non-zero on the first failure; its containers, volume and temporary files are removed.
# Environment: MESHPREP_IMAGE (default localhost/meshprep:test), MESHPREP_BASE_IMAGE (default
# localhost/debian:bookworm), MESHPREP_DEBIAN_MIRROR (default: apt's Debian source),
# MESHPREP_REBUILD_BASE=1 (debootstrap again), MESHPREP_GIT_REF (default HEAD).
set -euo pipefail

REPO=$(cd "$(dirname "$0")/.." && pwd)
IMAGE=${MESHPREP_IMAGE:-localhost/meshprep:test}
BASE=${MESHPREP_BASE_IMAGE:-localhost/debian:bookworm}
REF=${MESHPREP_GIT_REF:-HEAD}
PODMAN=(podman --runtime runc)   # crun cannot set rlimits under hybrid cgroups (v1 + unified)
NICE=(nice -n 10)                # other builds share the machine
EXAMPLES=/usr/local/share/meshprep/examples
SUFFIX="$$-$RANDOM"
RUN_NAME="meshprep-test-run-$SUFFIX"
SERVE_NAME="meshprep-test-serve-$SUFFIX"
VOLUME="meshprep-test-data-$SUFFIX"

say() { printf '[docker/test.sh %s] %s\n' "$(date +%H:%M:%S)" "$*"; }
fail() { printf '[docker/test.sh] FAILED: %s\n' "$*" >&2; exit 1; }
now() { date +%s.%N; }
# podman starts and removes a HEALTHCHECK's systemd timer with the container; without systemd (as
# on this kind of machine) it logs an error each time and runs no check by itself. quiet_podman
# drops those lines (and says so once); test.sh runs the check itself with `podman healthcheck run`.
quiet_podman() {
  local rc=0
  podman "$@" 2> "$TMP/podman.err" || rc=$?
  if grep -q 'unable to get systemd connection' "$TMP/podman.err"; then
    [[ -e $TMP/systemd-noted ]] || say >&2 "note: podman found no systemd, so no timer runs the HEALTHCHECK; test.sh runs it with 'podman healthcheck run'"
    touch "$TMP/systemd-noted"
  fi
  grep -v 'unable to get systemd connection' "$TMP/podman.err" >&2 || true
  return "$rc"
}
secs() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.1f", b - a}'; }

[[ $(id -u) -eq 0 ]] || fail "run as root (rootful podman, apt-get and debootstrap): sudo bash $0"
command -v git >/dev/null || fail "git is needed for the build context (git archive)"
git -C "$REPO" rev-parse --verify -q "$REF^{commit}" >/dev/null || fail "$REPO: no commit $REF"

TMP=$(mktemp -d /tmp/meshprep-docker-test.XXXXXX)
cleanup() {
  local rc=$?
  set +e
  for c in "$RUN_NAME" "$SERVE_NAME"; do
    podman container exists "$c" 2>/dev/null && podman rm -f -v -t 5 "$c" >/dev/null 2>&1
  done
  podman volume exists "$VOLUME" 2>/dev/null && podman volume rm -f "$VOLUME" >/dev/null 2>&1
  rm -rf "$TMP"
  ((rc == 0)) || echo "[docker/test.sh] exit $rc (containers, volume and $TMP removed)" >&2
}
trap cleanup EXIT
trap 'exit 130' INT TERM   # cleanup runs on Ctrl-C too

T_START=$(now)

# --- 1. packages -------------------------------------------------------------------------------
missing=()
for p in podman debootstrap runc; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  say "installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  "${NICE[@]}" apt-get update -qq
  "${NICE[@]}" apt-get install -y -qq "${missing[@]}" >/dev/null
fi
say "$(podman --version), $(runc --version | head -n 1)"

# runc refuses podman's default rlimits here ("error setting rlimit type 7"): containers.conf must
# clear them. Written only if there is none; an existing one is left alone.
CONF=/etc/containers/containers.conf
if [[ ! -e $CONF ]]; then
  say "writing $CONF with [containers] default_ulimits = [] (runc cannot set podman's default rlimits on this kernel)"
  mkdir -p /etc/containers
  printf '%s\n' "# Written by meshprep's docker/test.sh: runc cannot set podman's default rlimits" \
    "# under this kernel's hybrid cgroups (\"error setting rlimit type 7: operation not permitted\")." \
    "[containers]" "default_ulimits = []" > "$CONF"
elif ! grep -Eq '^[[:space:]]*default_ulimits[[:space:]]*=[[:space:]]*\[[[:space:]]*\]' "$CONF"; then
  say "warning: $CONF has no 'default_ulimits = []' under [containers]; if runc fails with 'error setting rlimit', add it"
fi

# --- 2. base image -----------------------------------------------------------------------------
# The Debian mirror (and security mirror) of the first enabled apt source with suite bookworm
# (bookworm-security), one-line (.list) or deb822 (.sources) format.
apt_source() {  # $1 = suite
  local f
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources; do
    [[ -f $f ]] || continue
    if [[ $f == *.sources ]]; then
      awk -v want="$1" '
        function flush() { if (types ~ /(^| )deb( |$)/ && enabled != "no" && (" " suites " ") ~ (" " want " ") && uri != "") { print uri; found = 1; exit } types = suites = uri = ""; enabled = "" }
        /^[[:space:]]*#/ { next }
        /^[[:space:]]*$/ { flush(); next }
        { key = tolower($1); sub(/:$/, "", key); $1 = ""; sub(/^ +/, "") }
        key == "types" { types = $0 } key == "suites" { suites = $0 } key == "uris" { split($0, u, " "); uri = u[1] }
        key == "enabled" { enabled = tolower($0) }
        END { if (!found) flush() }' "$f"
    else
      awk -v want="$1" '$1 == "deb" { i = 2; if ($2 ~ /^\[/) { while ($i !~ /\]$/) i++; i++ } if ($(i + 1) == want) { print $i; exit } }' "$f"
    fi
  done | head -n 1
}

T0=$(now)
if [[ ${MESHPREP_REBUILD_BASE:-0} != 1 ]] && podman image exists "$BASE"; then
  say "base image $BASE exists (cached; MESHPREP_REBUILD_BASE=1 makes it again)"
  BASE_SECONDS="cached"
else
  MIRROR=${MESHPREP_DEBIAN_MIRROR:-$(apt_source bookworm)}
  [[ -n $MIRROR ]] || fail "no Debian bookworm source in /etc/apt/sources.list{,.d/}: set MESHPREP_DEBIAN_MIRROR"
  SECURITY=$(apt_source bookworm-security)
  say "making $BASE: debootstrap --variant=minbase bookworm from $MIRROR"
  mkdir -p "$TMP/rootfs"
  "${NICE[@]}" debootstrap --variant=minbase bookworm "$TMP/rootfs" "$MIRROR" > "$TMP/debootstrap.log" 2>&1 \
    || { tail -n 20 "$TMP/debootstrap.log" >&2; fail "debootstrap (log above)"; }
  {
    echo "deb $MIRROR bookworm main"
    echo "deb $MIRROR bookworm-updates main"
    [[ -z $SECURITY ]] || echo "deb $SECURITY bookworm-security main"
  } > "$TMP/rootfs/etc/apt/sources.list"
  # Minimised as the official debian:bookworm-slim is (the Dockerfile's default base): apt keeps
  # no .debs or package caches, dpkg installs no docs (but copyrights), man pages or translations.
  # And what an image does not need: the downloaded .debs, the package lists, the logs.
  r=$TMP/rootfs
  clean='rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb /var/cache/apt/*.bin || true'
  printf '%s\n' "DPkg::Post-Invoke { \"$clean\"; };" "APT::Update::Post-Invoke { \"$clean\"; };" \
    'Dir::Cache::pkgcache "";' 'Dir::Cache::srcpkgcache "";' > "$r/etc/apt/apt.conf.d/docker-clean"
  echo 'Acquire::Languages "none";' > "$r/etc/apt/apt.conf.d/docker-no-languages"
  printf '%s\n' 'path-exclude /usr/share/doc/*' 'path-include /usr/share/doc/*/copyright' \
    'path-exclude /usr/share/man/*' 'path-exclude /usr/share/groff/*' 'path-exclude /usr/share/info/*' \
    'path-exclude /usr/share/lintian/*' 'path-exclude /usr/share/linda/*' \
    'path-exclude /usr/share/locale/*' 'path-include /usr/share/locale/locale.alias' \
    > "$r/etc/dpkg/dpkg.cfg.d/docker"
  find "$r/usr/share/doc" -mindepth 1 ! -type d ! -name copyright -delete
  find "$r/usr/share/doc" -mindepth 1 -type d -empty -delete
  find "$r/usr/share/locale" -mindepth 1 -maxdepth 1 ! -name locale.alias -exec rm -rf {} +
  rm -rf "$r"/usr/share/{man,groff,info,lintian,linda}/* "$r"/var/cache/apt/archives/*.deb \
         "$r"/var/cache/apt/*.bin "$r"/var/lib/apt/lists/* "$r"/var/log/*.log "$r"/var/log/apt/*
  tar -C "$TMP/rootfs" --numeric-owner -c . \
    | "${NICE[@]}" podman import --quiet --change 'CMD ["bash"]' \
        --message "debootstrap --variant=minbase bookworm $(date -u +%Y-%m-%dT%H:%M:%SZ)" - "$BASE" >/dev/null
  rm -rf "$TMP/rootfs"
  BASE_SECONDS=$(secs "$T0" "$(now)")
  say "base image made in ${BASE_SECONDS} s"
fi
BASE_ID=$(podman image inspect --format '{{.Id}}' "$BASE")
BASE_DIGEST=$(podman image inspect --format '{{.Digest}}' "$BASE")
say "base $BASE: image ID sha256:$BASE_ID, digest $BASE_DIGEST, created $(podman image inspect --format '{{.Created}}' "$BASE")"

# --- 3. build ----------------------------------------------------------------------------------
COMMIT=$(git -C "$REPO" rev-parse "$REF^{commit}")
mkdir -p "$TMP/ctx"
git -C "$REPO" archive "$COMMIT" | tar -x -C "$TMP/ctx"
[[ -z $(git -C "$REPO" status --porcelain --untracked-files=no 2>/dev/null) ]] \
  || say "note: the working tree has uncommitted changes; the image is built from commit ${COMMIT:0:12} only"
OLD_ID=$(podman image inspect --format '{{.Id}}' "$IMAGE" 2>/dev/null || true)
[[ -f $TMP/ctx/docker/Dockerfile.dockerignore ]] || fail "commit ${COMMIT:0:12} has no docker/Dockerfile.dockerignore"
say "building $IMAGE from commit ${COMMIT:0:12} (git archive: $(du -sh "$TMP/ctx" | cut -f1)), FROM sha256:${BASE_ID:0:12}"
T0=$(now)
# The ID, not the tag: the image is built from exactly the base printed above. --format docker:
# podman's default OCI format has no HEALTHCHECK (it is dropped with a warning). The ignore file
# keeps docs, tests and docker/ out of the context, so commits of only those reuse the build.
"${NICE[@]}" "${PODMAN[@]}" build --format docker --layers --build-arg "DEBIAN_IMAGE=$BASE_ID" \
  --ignorefile "$TMP/ctx/docker/Dockerfile.dockerignore" \
  --label "org.opencontainers.image.revision=$COMMIT" --label "meshprep.base-image=sha256:$BASE_ID" \
  -t "$IMAGE" -f "$TMP/ctx/docker/Dockerfile" "$TMP/ctx" > "$TMP/build.log" 2>&1 \
  || { tail -n 40 "$TMP/build.log" >&2; fail "podman build (last lines above)"; }
BUILD_SECONDS=$(secs "$T0" "$(now)")
NEW_ID=$(podman image inspect --format '{{.Id}}' "$IMAGE")
if [[ -n $OLD_ID && $OLD_ID != "$NEW_ID" ]]; then  # the image this build replaced (untagged now)
  if podman rmi "$OLD_ID" >/dev/null 2>&1; then say "removed the previous $IMAGE (${OLD_ID:0:12})"; fi
fi
cached=$(grep -c -- '--> Using cache' "$TMP/build.log" || true)
steps=$(grep 'STEP [0-9]*/' "$TMP/build.log" | grep -vc ': FROM ' || true)
say "image built in ${BUILD_SECONDS} s ($cached of $steps steps from the layer cache)"
# The build stage's ldd + dpkg -S list, as the log shows it (after "Using cache" it is not there).
pkgs=$(awk '/STEP .*: RUN ldd/ {on = 1; next} on && /^(-->|\[[0-9]\/[0-9]\] STEP|STEP)/ {on = 0} on && /^[a-z0-9][a-z0-9.+:-]*$/' "$TMP/build.log" | tr '\n' ' ')
[[ -z $pkgs ]] || say "runtime packages (ldd + dpkg -S): $pkgs"
podman image ls --format '{{.Repository}}:{{.Tag}}  {{.ID}}  {{.Size}}' "$IMAGE"
SIZE=$(podman image inspect --format '{{.Size}}' "$IMAGE")
say "image size $((SIZE / 1000 / 1000)) MB ($SIZE bytes)"
user=$(podman image inspect --format '{{.Config.User}}' "$IMAGE")
[[ $user == 10001:10001 ]] || fail "image user is '$user', expected 10001:10001"
[[ $(podman image inspect --format '{{json .Config.Healthcheck}}' "$IMAGE") == *healthz* ]] \
  || fail "the image has no HEALTHCHECK (built in OCI format?)"
version=$("${PODMAN[@]}" run --rm --no-healthcheck "$IMAGE" --version)
say "$IMAGE: $version, user $user"

# --- 4. meshprep run ---------------------------------------------------------------------------
T_SMOKE=$(now)
# As compose runs it: non-root, read-only root, no capabilities; outputs in a mounted folder.
HARDEN=(--read-only --tmpfs /tmp --cap-drop ALL --security-opt no-new-privileges)
mkdir -p "$TMP/out"
chown 10001:10001 "$TMP/out"
say "meshprep run $EXAMPLES/bracket_clean.json --output-dir /out (mounted $TMP/out)"
"${PODMAN[@]}" run --name "$RUN_NAME" --no-healthcheck "${HARDEN[@]}" -v "$TMP/out:/out" "$IMAGE" \
  run "$EXAMPLES/bracket_clean.json" --output-dir /out > "$TMP/run.json" 2> "$TMP/run.log" \
  || { cat "$TMP/run.log" "$TMP/run.json" >&2; fail "meshprep run in the container"; }
podman rm -v "$RUN_NAME" >/dev/null
report_status() {  # the top-level "status" of a report or result JSON
  python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["status"])' "$1" 2>/dev/null \
    || sed -n 's/^  "status": "\([a-z_]*\)".*/\1/p' "$1"
}
report=$(find "$TMP/out" -name bracket_clean.report.json)
mesh=$(find "$TMP/out" -name bracket_clean.stl)
[[ -s $report && -s $mesh ]] || { ls -lR "$TMP/out" >&2; fail "run wrote no report or mesh into the volume"; }
[[ $(report_status "$report") == succeeded ]] || { cat "$report" >&2; fail "run: report status is not succeeded"; }
[[ $(stat -c %u "$mesh") == 10001 ]] || fail "the mesh is owned by uid $(stat -c %u "$mesh"), not 10001"
html=$(find "$TMP/out" -name bracket_clean.report.html)
grep -q 'id="view-canvas"' "$html" || fail "the HTML report has no 3D view (libjs-three missing from the image?)"
say "run ok: ${report#"$TMP/out/"} says succeeded, ${mesh#"$TMP/out/"} $(stat -c %s "$mesh") bytes, owned by uid 10001; the HTML report has its 3D view"

# --- 5. serve, healthcheck, submit -------------------------------------------------------------
head -c 32 /dev/urandom | od -An -tx1 | tr -d ' \n' > "$TMP/token"
chown 10001:10001 "$TMP/token"
chmod 600 "$TMP/token"
podman volume create "$VOLUME" >/dev/null   # a named volume gets the image's /data (input/, state/)
say "serve: default command, token mounted at /run/secrets/meshprep_token, volume $VOLUME at /data"
quiet_podman --runtime runc run -d --name "$SERVE_NAME" "${HARDEN[@]}" -v "$VOLUME:/data" \
  -v "$TMP/token:/run/secrets/meshprep_token:ro" -p 127.0.0.1::8080 "$IMAGE" >/dev/null
# podman runs HEALTHCHECKs from systemd timers; without systemd (or with it) `podman healthcheck
# run` runs the image's check now and records the result in the container's health status.
say "health status at start: $(podman inspect --format '{{.State.Health.Status}}' "$SERVE_NAME")"
T0=$(now)
healthy=0
for _ in $(seq 60); do
  [[ $(podman inspect --format '{{.State.Running}}' "$SERVE_NAME") == true ]] \
    || { podman logs "$SERVE_NAME" >&2; fail "serve exited (logs above)"; }
  if podman healthcheck run "$SERVE_NAME" >/dev/null 2>&1; then healthy=1; break; fi
  sleep 1
done
((healthy)) || { podman logs "$SERVE_NAME" >&2; fail "HEALTHCHECK did not pass in 60 s (logs above)"; }
status=$(podman inspect --format '{{.State.Health.Status}}' "$SERVE_NAME")
[[ $status == healthy ]] || fail "health status is '$status' after a passing check"
say "HEALTHCHECK passed after $(secs "$T0" "$(now)") s: health status $status"
port=$(podman port "$SERVE_NAME" 8080/tcp | head -n 1)
if command -v curl >/dev/null; then
  health=$(curl -fsS "http://$port/healthz" | tr -d ' \n') || fail "GET http://$port/healthz from the host"
  code=$(curl -s -o /dev/null -w '%{http_code}' "http://$port/v1/jobs/0")
  [[ $code == 401 ]] || fail "GET /v1/jobs/0 without the token answered $code, not 401"
  say "published port $port: /healthz $health; without the token 401"
fi
say "meshprep submit --wait $EXAMPLES/bracket_clean.json (client in the container)"
"${PODMAN[@]}" exec "$SERVE_NAME" meshprep submit --server http://127.0.0.1:8080 \
  --token-file /run/secrets/meshprep_token --wait --timeout 300 --output-dir /tmp/submit \
  "$EXAMPLES/bracket_clean.json" > "$TMP/submit.json" 2> "$TMP/submit.log" \
  || { cat "$TMP/submit.log" "$TMP/submit.json" >&2; podman logs "$SERVE_NAME" >&2; fail "meshprep submit --wait"; }
[[ $(report_status "$TMP/submit.json") == succeeded ]] || { cat "$TMP/submit.json" >&2; fail "submit: job status is not succeeded"; }
remote_report=$("${PODMAN[@]}" exec "$SERVE_NAME" find /tmp/submit -name bracket_clean.report.json)
[[ -n $remote_report ]] || fail "submit downloaded no report"
"${PODMAN[@]}" exec "$SERVE_NAME" cat "$remote_report" > "$TMP/submit.report.json"
[[ $(report_status "$TMP/submit.report.json") == succeeded ]] || fail "submit: downloaded report status is not succeeded"
say "submit ok: job succeeded, report ${remote_report} says succeeded"
T0=$(now)
quiet_podman stop -t 60 "$SERVE_NAME" >/dev/null
exit_code=$(podman inspect --format '{{.State.ExitCode}}' "$SERVE_NAME")
say "serve stopped (SIGTERM) in $(secs "$T0" "$(now)") s, exit code $exit_code"
[[ $exit_code == 0 ]] || { podman logs "$SERVE_NAME" 2>&1 | tail -n 20 >&2; fail "serve exited with $exit_code after SIGTERM"; }
quiet_podman rm -v "$SERVE_NAME" >/dev/null
SMOKE_SECONDS=$(secs "$T_SMOKE" "$(now)")

[[ $BASE_SECONDS == cached ]] && base_note="cached" || base_note="made in $BASE_SECONDS s"
say "PASSED: base sha256:${BASE_ID:0:12} ($base_note), build ${BUILD_SECONDS} s, image $((SIZE / 1000 / 1000)) MB, smoke test ${SMOKE_SECONDS} s, total $(secs "$T_START" "$(now)") s"
say "$IMAGE is kept for reuse (podman rmi $IMAGE removes it; $BASE is the cached base)"
