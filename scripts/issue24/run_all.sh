#!/usr/bin/env bash
# Issue 24: the exact commands behind docs/results.md §12 (2-core machine, 2 runs at a
# time; run directories under runs/exp24/, left outside git). ONEDEMO is a binary built
# from the commit stated in §12 (the seed experiments ran on 3299792, whose defaults are
# still burn, hence the explicit --set; the lockstep example on fe91b89).
set -euo pipefail
ONEDEMO=${ONEDEMO:-target/release/onedemo}
LOCKSTEP=${LOCKSTEP:-target/release/examples/lockstep}
O=${O:-runs/exp24}
X=(experiment --env point-multi-goal --threads 2)
BURN=(--set 'sac.engine="burn"' --set 'imitation.engine="burn"')
FUSED=(--set 'sac.engine="fused"' --set 'imitation.engine="fused"')
# Seeds 0-9 of burn, of fused SAC + burn imitation and of the control were run in issue 13
# (docs/results.md §6); this issue added:
"$ONEDEMO" "${X[@]}" --seeds 20 "${FUSED[@]}" --out "$O/fused-both-0-19"
"$ONEDEMO" "${X[@]}" --seeds 10 --first-seed 10 "${BURN[@]}" --out "$O/burn-10-19"
"$ONEDEMO" "${X[@]}" --seeds 10 --first-seed 10 "${BURN[@]}" --set sac.tau=0.005000001 --out "$O/control-10-19"
"$ONEDEMO" "${X[@]}" --seeds 10 --set 'sac.engine="burn"' --set 'imitation.engine="fused"' --out "$O/burnsac-fusedimit-0-9"
"$ONEDEMO" "${X[@]}" --seeds 20 --first-seed 20 "${FUSED[@]}" --out "$O/fused-both-20-39"
# Lockstep: burn drives, a fused (or 2-ulp-perturbed burn) copy shadows SAC and E + π.
L="$O/lockstep"; mkdir -p "$L"
for s in 0 1 2; do
  "$LOCKSTEP" --primary burn --shadow fused --imitation-shadow --seed $s --every 10 --eval --out "$L/burn-fused-s$s.csv"
  "$LOCKSTEP" --primary burn --shadow burn --shadow-tau 0.005000001 --imitation-control-lr 0.0010000002 \
    --seed $s --every 10 --eval --out "$L/burn-tau-s$s.csv"
done
"$LOCKSTEP" --primary fused --shadow burn --seed 0 --every 10 --eval --out "$L/fused-burn-s0.csv"
# The tables of §12:
B0="burn=@0:0.869,1:0.860,2:0.890,3:0.857,4:0.873,5:0.806,6:0.754,7:0.828,8:0.815,9:0.819"
C0="control=@0:0.906,1:0.793,2:0.865,3:0.852,4:0.862,5:0.753,6:0.808,7:0.886,8:0.836,9:0.897"
F0="fusedsac-burnimit=@0:0.786,1:0.746,2:0.825,3:0.823,4:0.888,5:0.772,6:0.540,7:0.763,8:0.786,9:0.837"
python3 scripts/paired_tost.py "$B0" "burn=$O/burn-10-19" "$C0" "control=$O/control-10-19" \
  "fused-both=$O/fused-both-0-19" "$F0" "burnsac-fusedimit=$O/burnsac-fusedimit-0-9"
python3 scripts/paired_tost.py "$B0" "burn=$O/burn-10-19" "fused-both=$O/fused-both-0-19,$O/fused-both-20-39"
python3 scripts/lockstep_summary.py docs/results/issue24-lockstep.png \
  "burn→fused s0=$L/burn-fused-s0.csv" "control s0=$L/burn-tau-s0.csv" \
  "burn→fused s1=$L/burn-fused-s1.csv" "control s1=$L/burn-tau-s1.csv" \
  "burn→fused s2=$L/burn-fused-s2.csv" "control s2=$L/burn-tau-s2.csv" \
  "fused→burn s0=$L/fused-burn-s0.csv" \
  "E+π burn→fused s0=$L/burn-fused-s0.csv.imitation.csv" "E+π control s0=$L/burn-tau-s0.csv.imitation.csv" \
  "E+π burn→fused s1=$L/burn-fused-s1.csv.imitation.csv" "E+π control s1=$L/burn-tau-s1.csv.imitation.csv" \
  "E+π burn→fused s2=$L/burn-fused-s2.csv.imitation.csv" "E+π control s2=$L/burn-tau-s2.csv.imitation.csv"
