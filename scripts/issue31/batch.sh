#!/usr/bin/env bash
# Runs the lines of a variants file two at a time (the machine's 2 cores):
#   scripts/issue31/batch.sh FILE
# each line: ENV NAME SEED [--set key=value ...]  (see run.sh; RUNNER=chosen.sh: chosen.sh); '#' starts a comment.
set -uo pipefail
grep -v '^\s*#' "$1" | grep -v '^\s*$' | while read -r line; do
  read -r env name seed rest <<<"$line"
  mkdir -p runs/issue31/logs
  echo "$line"
  eval "scripts/issue31/${RUNNER:-run.sh} $env $name $seed $rest" > "runs/issue31/logs/$env-$name-$seed.log" 2>&1
done
