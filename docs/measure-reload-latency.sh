#!/usr/bin/env bash
# Reload latency of live mode: file write → first frame with the new shader, over 20 edits of the default
# pipeline's lighting shader (alternating two versions), in a copy of the project so nothing here is touched.
# Needs a display (e.g. `Xvfb :1 & DISPLAY=:1`). Prints each figure and the median.
# Usage: docs/measure-reload-latency.sh [path/to/pipewright]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/target/release/pipewright}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cp -r "$root/pipelines" "$root/shaders" "$root/assets" "$work/"
shader="$work/shaders/toon_lighting.wgsl"
cp "$shader" "$work/a.wgsl"
sed 's/return vec4<f32>(s.albedo \* i \* u.light_color, 1.0);/return vec4<f32>(s.albedo * i * u.light_color * 0.5, 1.0);/' "$shader" > "$work/b.wgsl"
{
    echo "frames 3"
    for i in $(seq 10); do
        echo "copy $work/b.wgsl $shader"; echo "wait-reload 60"; echo "frames 2"
        echo "copy $work/a.wgsl $shader"; echo "wait-reload 60"; echo "frames 2"
    done
    echo "quit"
} > "$work/script.txt"
export WGPU_BACKEND="${WGPU_BACKEND:-vulkan}" WGPU_ADAPTER_NAME="${WGPU_ADAPTER_NAME:-llvmpipe}"
"$bin" run "$work/pipelines/ssao_toon.ron" --size 960x540 --script "$work/script.txt" 2>/dev/null \
    | grep '^reload latency' | awk '{print $3}' | sort -n | tee "$work/latency.txt"
awk '{a[NR]=$1} END {m = (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2; printf "median of %d edits: %.1f ms\n", NR, m}' "$work/latency.txt"
