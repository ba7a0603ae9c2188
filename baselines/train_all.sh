#!/usr/bin/env bash
# Trains every learned baseline over five seeds, two runs at a time (one per core), on the
# training mixture (baselines/mixture.py): a quarter of the environments in denser traffic, and
# for PPO from DAgger a quarter on narrower, bendier rivers; PPO from scratch with 6 of its 16
# environments in each:
#   ppo/seed_K         PPO from scratch, 3 M steps
#   dagger/seed_K      DAgger from colreg-apf-r2, 6 iterations
#   ppo-dagger/seed_K  PPO initialised from dagger/seed_K, 1.5 M steps
# under OUT (default runs/), each run's wall time in OUT/wall_times.tsv.
#
#   bash baselines/train_all.sh [OUT]
set -euo pipefail
out=${1:-runs}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
timed() { # NAME COMMAND...: runs COMMAND, appends its wall time to the log
    local name=$1 start
    shift
    start=$(date +%s)
    "$@" >"$out/$name.log" 2>&1
    printf '%s\t%s s\n' "$name" "$(($(date +%s) - start))" >>"$out/wall_times.tsv"
}
scratch() {
    timed "ppo-$1" python "$here/train_ppo.py" --steps 3000000 --dense-envs 6 --river-envs 6 \
        --seed "$1" --out "$out/ppo/seed_$1"
}
imitation() { # then seed 4 of PPO from scratch, which balances the two lanes
    for k in 0 1 2 3 4; do
        timed "dagger-$k" python "$here/bc_dagger.py" --seed "$k" --out "$out/dagger/seed_$k"
    done
    for k in 0 1 2 3 4; do
        timed "ppo-dagger-$k" python "$here/train_ppo.py" --init "$out/dagger/seed_$k" --lr 1e-4 \
            --steps 1500000 --seed "$k" --out "$out/ppo-dagger/seed_$k"
    done
    scratch 4
}
imitation &
(for k in 0 1 2 3; do scratch "$k"; done) &
wait
cat "$out/wall_times.tsv"
