#!/usr/bin/env bash
# Issue 25, sixth sitting: keep a copy of a run directory at every checkpoint (the run itself keeps
# only its latest), so that the checkpoint of the record with the best One-Demo score on the
# validation demos can be evaluated on the held-out demos afterwards. Polls; stops when the run's
# process has ended and the last checkpoint is copied. Usage: snapshots.sh RUN_DIR PID
set -euo pipefail
run=$1 pid=$2
mkdir -p "$run.snapshots"
last=
copy() {
  [ -f "$run/checkpoint/state.json" ] || return 0
  local it
  it=$(python3 -c "import json,sys;print(json.load(open(sys.argv[1]))['iteration'])" "$run/checkpoint/state.json" 2>/dev/null) || return 0
  [ "$it" = "$last" ] && return 0
  local dst="$run.snapshots/it-$it"
  rm -rf "$dst.tmp" && mkdir -p "$dst.tmp"
  cp -r "$run/checkpoint" "$run/config.toml" "$run/references.json" "$dst.tmp/" && rm -rf "$dst" && mv "$dst.tmp" "$dst"
  last=$it
}
while kill -0 "$pid" 2>/dev/null; do copy; sleep 15; done
copy
