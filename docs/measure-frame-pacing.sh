#!/usr/bin/env bash
# Live frame time against headless GPU time per frame (issue 12): does the live loop keep the GPU busy, or does it
# wait for each frame? Per round, interleaved: the live window for SHORT and for LONG frames (the wall-clock
# difference over LONG - SHORT frames is the live frame time, start-up cancelled), then headless `render --timings`
# for LONG frames (the median GPU time per frame from timestamp queries, every pass summed). Prints each round and
# the median, minimum and maximum of the live ÷ headless ratio.
# Needs a display (e.g. `Xvfb :1 & DISPLAY=:1`).
# Usage: docs/measure-frame-pacing.sh [path/to/pipewright] [WxH] [rounds] [pipeline]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/target/release/pipewright}"
size="${2:-640x360}"
rounds="${3:-5}"
pipeline="${4:-$root/pipelines/ssao_toon.ron}"
short=20
long=120
export WGPU_BACKEND="${WGPU_BACKEND:-vulkan}" WGPU_ADAPTER_NAME="${WGPU_ADAPTER_NAME:-llvmpipe}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

wall() { # seconds the command takes
    local start end
    start=$(date +%s.%N)
    "$@" >/dev/null 2>&1
    end=$(date +%s.%N)
    echo "$end - $start" | bc -l
}

for round in $(seq "$rounds"); do
    live_short=$(wall "$bin" run "$pipeline" --size "$size" --frames "$short")
    live_long=$(wall "$bin" run "$pipeline" --size "$size" --frames "$long")
    gpu=$("$bin" render "$pipeline" --size "$size" --frames "$long" --timings -o "$work/out.png" 2>/dev/null \
        | awk '$1 == "total" {print $2}')
    live=$(echo "($live_long - $live_short) * 1000 / ($long - $short)" | bc -l)
    ratio=$(echo "$live / $gpu" | bc -l)
    printf 'round %d: live %.1f ms/frame, headless GPU %.1f ms/frame, ratio %.3f\n' "$round" "$live" "$gpu" "$ratio"
    echo "$ratio" >> "$work/ratios.txt"
done
sort -n "$work/ratios.txt" | awk '{a[NR]=$1} END {
    m = (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2
    printf "live ÷ headless over %d rounds: median %.3f, min %.3f, max %.3f\n", NR, m, a[1], a[NR]
}'
