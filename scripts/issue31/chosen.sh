#!/usr/bin/env bash
# One variant of the chosen config (configs/ENV.toml), on the validation demos:
#   scripts/issue31/chosen.sh ENV NAME SEED [--set key=value ...]
# Trains into runs/issue31/ENV/NAME-seedSEED (resumes it when a checkpoint is there).
# Unlike run.sh it starts from the committed choice, not from the paper's config.
set -euo pipefail
env=$1 name=$2 seed=$3; shift 3
bin=${BIN:-target/release/onedemo}
out=runs/issue31/$env/$name-seed$seed
if [[ -f $out/checkpoint/state.json ]]; then
  exec "$bin" train --resume "$out"
fi
exec "$bin" train --config "configs/$env.toml" --seed "$seed" --out "$out" \
  --set demos="\"assets/demos/validation/$env\"" "$@"
