#!/usr/bin/env bash
# Reload latency of live mode: file write → first frame with the new pipeline, over edits of the default pipeline's
# lighting shader (alternating two versions, each a rename-into-place save), in a copy of the project so nothing
# here is touched. Two sizes, interleaved (ROUNDS rounds of SMALL then LARGE, EDITS/ROUNDS edits each), so a
# machine that gets busier affects both alike. Prints, per size, the median and spread (min, 10–90 %, max) of the
# total and of its parts:
#   seen     write → the watcher's first event of the burst
#   built    seen → the new executor swapped in (settle timer, worker thread, rebuild, hand-over)
#   rebuild  load + compile + executor build on the worker (part of `built`)
#   to frame swapped in → the first frame with it submitted and presented
#   frame    that frame's own CPU time
# Needs a display (e.g. `Xvfb :1 & DISPLAY=:1`).
# Usage: docs/measure-reload-latency.sh [path/to/pipewright]   (default target/release/pipewright)
#        EDITS=20 ROUNDS=2 SIZES="320x180 960x540" docs/measure-reload-latency.sh
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/target/release/pipewright}"
edits="${EDITS:-20}"
rounds="${ROUNDS:-2}"
sizes="${SIZES:-320x180 960x540}"
per_round=$(( (edits + rounds - 1) / rounds ))
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cp -r "$root/pipelines" "$root/shaders" "$root/assets" "$work/"
shader="$work/shaders/toon_lighting.wgsl"
cp "$shader" "$work/a.wgsl"
sed 's/return vec4<f32>(s.albedo \* i \* u.light_color, 1.0);/return vec4<f32>(s.albedo * i * u.light_color * 0.5, 1.0);/' "$shader" > "$work/b.wgsl"
cmp -s "$work/a.wgsl" "$work/b.wgsl" && { echo "the edit did not apply: update this script" >&2; exit 1; }
{
    echo "frames 5"
    for i in $(seq "$per_round"); do
        if [ $((i % 2)) -eq 1 ]; then v=b; else v=a; fi
        # Every edit is new text (a numbered comment), as when a person types: no compiled pipeline of an earlier
        # edit can serve it, so the edited pass compiles each time (the others come from the pipeline cache).
        { cat "$work/$v.wgsl"; echo "// edit $i"; } > "$work/edit-$i.wgsl"
        # A few frames between edits; the script's `wait-reload` leaves the window idle, as it is while a person
        # saves in the editor (it redraws on a change only).
        echo "copy $work/edit-$i.wgsl $shader"; echo "wait-reload 60"; echo "expect ok"; echo "frames 3"
    done
    echo "quit"
} > "$work/script.txt"
export WGPU_BACKEND="${WGPU_BACKEND:-vulkan}" WGPU_ADAPTER_NAME="${WGPU_ADAPTER_NAME:-llvmpipe}"
echo "adapter: $WGPU_BACKEND/$WGPU_ADAPTER_NAME; $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg)"
for round in $(seq "$rounds"); do
    for size in $sizes; do
        cp "$work/a.wgsl" "$shader"
        "$bin" run "$work/pipelines/ssao_toon.ron" --size "$size" --script "$work/script.txt" 2>/dev/null \
            | grep '^reload latency' \
            | sed -E 's/^reload latency: ([0-9.]+) ms.*seen ([0-9.]+), seen → built ([0-9.]+) of which rebuild ([0-9.]+), built → frame done ([0-9.]+), this frame ([0-9.]+), frames before ([0-9.]+)\)$/\1 \2 \3 \4 \5 \6 \7/' \
            >> "$work/$size.txt"
    done
done
for size in $sizes; do
    echo "== $size: $(wc -l < "$work/$size.txt") edits"
    for column in 1:total 2:seen 3:built 4:rebuild 5:'to frame' 6:frame 7:steady; do
        n="${column%%:*}"; name="${column#*:}"
        cut -d' ' -f"$n" "$work/$size.txt" | sort -n | awk -v name="$name" '
            { a[NR] = $1 }
            END {
                m = (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2
                lo = a[int(NR * 0.1) + 1]; hi = a[int(NR * 0.9) > 0 ? int(NR * 0.9) : 1]
                printf "  %-9s median %7.1f ms   min %7.1f   10-90%% %7.1f-%-7.1f   max %7.1f\n", name, m, a[1], lo, hi, a[NR]
            }'
    done
done
