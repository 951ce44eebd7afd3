#!/usr/bin/env bash
# Writes assets/profiles/boltzmann-beta2.toml: the profile `cobot fit` fits
# to a beta = 2 `boltzmann` player (100 episodes with the `goal` robot on
# five shipped levels, seeds 1..20). The targets benchmark of issue 24
# (`cobot bench --targets`) plays it as `profile:assets/profiles/boltzmann-beta2.toml`.
# Usage: assets/profiles/fit-boltzmann-beta2.sh [path/to/cobot]
set -euo pipefail
cobot=${1:-cobot}
cd "$(dirname "$0")/../.."
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
for level in 03-split-the-work 05-kitchen-counter 07-garden-salad 09-seven-veg 12-big-kitchen; do
    for seed in $(seq 1 20); do
        "$cobot" sim "$level" --model goal --human boltzmann --beta 2 --seed "$seed" \
            --record "$dir/$level-$seed.jsonl" > /dev/null
    done
done
rm -f assets/profiles/boltzmann-beta2.toml
"$cobot" fit "$dir" --out assets/profiles/boltzmann-beta2.toml
