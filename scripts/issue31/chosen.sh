#!/usr/bin/env bash
# One variant of the chosen config (configs/ENV.toml), on the validation demos:
#   scripts/issue31/chosen.sh ENV NAME SEED [--set key=value ...]
# run.sh with BASE=chosen: from the committed choice, not from the paper's config.
BASE=chosen exec "$(dirname "$0")/run.sh" "$@"
