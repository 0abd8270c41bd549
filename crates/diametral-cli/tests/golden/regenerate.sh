#!/usr/bin/env bash
# Regenerates the golden outputs from the configs in this directory (run from anywhere with
# the `diametral` binary given as $1, default: the workspace's release build). Only for a
# documented correction: commit the regenerated files on their own, with the reason.
set -euo pipefail
cd "$(dirname "$0")"
B=${1:-../../../../target/release/diametral}
for d in */; do
    d=${d%/}
    [ -f "$d/config.toml" ] || continue
    tmp=$(mktemp -d)
    "$B" simulate "$d/config.toml" --out "$tmp/out" >/dev/null
    for f in summary.json trajectory.csv legs.csv forces.csv; do cp "$tmp/out/$f" "$d/$f"; done
    rm -rf "$tmp"
done
# The sweep: a small four-legs grid (5 x 5 designs).
"$B" sweep --preset four-legs --vary gait.theta0_deg=72:80:2 \
    --vary gait.profile.rate_mps=0.1:0.3:0.05 --threads 1 --out sweep-four-legs.csv >/dev/null
