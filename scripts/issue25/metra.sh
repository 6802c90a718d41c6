#!/usr/bin/env bash
# Issue 25, fourth sitting: the METRA explorer (explorer = "metra") on hopper, with the forward
# position integrated from the declared velocity (metra.position = true: Hopper's observation
# omits x, and without it a periodic gait's progress telescopes to ~0). Validation demos only,
# as §15. Resumable: a run directory with a checkpoint is resumed to its iteration count.
#   STAGE=1: M-2d (skill_dim 2, METRA's default for the state-based robots) and M-1d (skill_dim 1:
#            z = ±1, forward or backward), training seed 100, ITER iterations (two at a time)
#   STAGE=2: φ without the velocities, whose jumps at impacts bind the constraint (stage 1's
#            diagnosis): X-1d (metra.phi_dims = []: φ reads x alone, skill_dim 1) and Q-2d
#            (phi_dims = the five position entries of hopper's observation, and x; skill_dim 2)
set -euo pipefail
ONEDEMO=${ONEDEMO:-target/release/onedemo}
O=${O:-runs/issue25/metra}
ITER=${ITER:-150}
mkdir -p "$O"
one() { # name, seed, iterations, extra --set arguments...
  local dir=$O/$1 seed=$2 it=$3
  shift 3
  if [ -d "$dir/checkpoint" ]; then
    "$ONEDEMO" train --resume "$dir" --iterations "$it"
  else
    "$ONEDEMO" train --env hopper --seed "$seed" --set explorer='"metra"' \
      --set metra.position=true --set eval_every=10 --set checkpoint_every=10 \
      --set demos='"assets/demos/validation/hopper"' --set loop.imitation_steps=100 \
      --iterations "$it" --out "$dir" "$@"
  fi
}
#   STAGE=3: X-1d with survival bonus b = 0.1 (X-1d-b0.1): stage 2's diagnosis is that b = 1
#            outweighs the progress reward (≈ 0.37 per step at the demos' 2.3 m/s) — hopping at
#            the expert's speed pays 1.37 per step against standing's 1; b = 0.1 puts moving
#            against surviving near Hopper's own reward's ratio (any b > 0 still pays standing
#            over falling)
#   STAGE=4: X-1d-b0.1's setting on training seed 101
#   STAGE=5: φ on x and the torso height (metra.phi_dims = [0]), skill_dim 2, b = 0.1, seed 101
#            (XZ-2d-b0.1-s101; run at nice 19 beside CI)
#   STAGE=6 (fifth sitting): stage 3's forward skill runs at the demos' speed but falls at step
#            ~200. Two single changes on X-1d-b0.1 (seed 100): SAC 256 units wide (W256: the
#            width SB3 / CleanRL use on Hopper, against Table 1's 64) and a smaller survival
#            bonus b = 0.03 (b0.03)
#   STAGE=7: b0.03's forward skill falls sooner than b0.1's (133 against 225 steps): the bonus
#            the other way, b = 0.3 (b0.3, seed 100)
#   STAGE=8: X-1d-b0.1 with metra.labels = "mean" (E and π learn ρ's mean action for each
#            trajectory's skill, DART's labels as on Reach, §13.11), seeds 100 (L-mean) and 101
#            (L-mean-s101); ρ and so B are those of X-1d-b0.1 (imitation never feeds back into ρ)
#   STAGE=9 (sixth sitting): L-mean-s101 again with keep_best = true (which changes nothing
#            learned: the records must equal L-mean-s101's) to ITER iterations, so that best/
#            holds the state at its best validation record for the held-out check
#   STAGE=10: π hops at seed 100's iteration 70 while ρ's skills fall (§15.4): π learns a little
#            each iteration, so it averages ρ's labels over iterations. One change each on L-mean
#            (seed 100, the same B): loop.imitation_steps 30 (a longer average, L-mean-i30) and
#            300 (π follows the latest ρ more closely, L-mean-i300); keep_best = true
#   STAGE=11: L-mean-i300's setting on seeds 101 and 102 (L-mean-s101's and L-mean-s102's B),
#            ITER iterations
case ${STAGE:-1} in
  1) one M-2d 100 "$ITER" > "$O/M-2d.log" 2>&1 &
     one M-1d 100 "$ITER" --set metra.skill_dim=1 > "$O/M-1d.log" 2>&1 & ;;
  2) one X-1d 100 "$ITER" --set metra.skill_dim=1 --set 'metra.phi_dims=[]' > "$O/X-1d.log" 2>&1 &
     one Q-2d 100 "$ITER" --set 'metra.phi_dims=[0,1,2,3,4]' > "$O/Q-2d.log" 2>&1 & ;;
  3) one X-1d-b0.1 100 "$ITER" --set metra.skill_dim=1 --set 'metra.phi_dims=[]' \
       --set metra.survival_bonus=0.1 > "$O/X-1d-b0.1.log" 2>&1 & ;;
  4) one X-1d-b0.1-s101 101 "$ITER" --set metra.skill_dim=1 --set 'metra.phi_dims=[]' \
       --set metra.survival_bonus=0.1 > "$O/X-1d-b0.1-s101.log" 2>&1 & ;;
  5) one XZ-2d-b0.1-s101 101 "$ITER" --set 'metra.phi_dims=[0]' \
       --set metra.survival_bonus=0.1 > "$O/XZ-2d-b0.1-s101.log" 2>&1 & ;;
  6) one W256 100 "$ITER" --set metra.skill_dim=1 --set 'metra.phi_dims=[]' \
       --set metra.survival_bonus=0.1 --set sac.hidden=256 > "$O/W256.log" 2>&1 &
     one b0.03 100 "$ITER" --set metra.skill_dim=1 --set 'metra.phi_dims=[]' \
       --set metra.survival_bonus=0.03 > "$O/b0.03.log" 2>&1 & ;;
  7) one b0.3 100 "$ITER" --set metra.skill_dim=1 --set 'metra.phi_dims=[]' \
       --set metra.survival_bonus=0.3 > "$O/b0.3.log" 2>&1 & ;;
  8) one "L-mean${SUFFIX:-}" "${SEED:-100}" "$ITER" --set metra.skill_dim=1 --set 'metra.phi_dims=[]' \
       --set metra.survival_bonus=0.1 --set metra.labels='"mean"' \
       > "$O/L-mean${SUFFIX:-}.log" 2>&1 & ;;
  9) one L-mean-s101-best 101 "$ITER" --set metra.skill_dim=1 --set 'metra.phi_dims=[]' \
       --set metra.survival_bonus=0.1 --set metra.labels='"mean"' --set keep_best=true \
       > "$O/L-mean-s101-best.log" 2>&1 & ;;
  10) for n in 30 300; do
        one "L-mean-i$n" 100 "$ITER" --set metra.skill_dim=1 --set 'metra.phi_dims=[]' \
          --set metra.survival_bonus=0.1 --set metra.labels='"mean"' --set keep_best=true \
          --set loop.imitation_steps=$n > "$O/L-mean-i$n.log" 2>&1 &
      done ;;
  11) for seed in 101 102; do
        one "L-mean-i300-s$seed" $seed "$ITER" --set metra.skill_dim=1 --set 'metra.phi_dims=[]' \
          --set metra.survival_bonus=0.1 --set metra.labels='"mean"' --set keep_best=true \
          --set loop.imitation_steps=300 > "$O/L-mean-i300-s$seed.log" 2>&1 &
      done ;;
esac
wait
