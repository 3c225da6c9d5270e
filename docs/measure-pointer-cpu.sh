#!/usr/bin/env bash
# CPU of live mode while the pointer moves without a button (issue 28): a scripted pointer visits the view and the
# panel at about 60 events a second (`pointer X Y`, one frame, `sleep 0.016`), and the process's CPU time over that
# stretch is printed as a share of one core (`print-cpu`), with the number of pipeline runs (there should be none).
# Needs a display (e.g. `Xvfb :1 & DISPLAY=:1`).
# Usage: docs/measure-pointer-cpu.sh [path/to/pipewright] [SIZE] [EVENTS]   (defaults target/release/pipewright,
#        960x540, 600)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/target/release/pipewright}"
size="${2:-960x540}"
events="${3:-600}"
width="${size%x*}"
height="${size#*x}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
{
    echo "frames 5"
    echo "mark-runs"
    echo "mark-cpu"
    for i in $(seq "$events"); do
        # A slow sweep over the view and the panel (320 px beside it), back and forth.
        x=$(( (i * 7) % (width + 320) ))
        y=$(( (i * 3) % height ))
        echo "pointer $x $y"; echo "frames 1"; echo "sleep 0.016"
    done
    echo "print-cpu"
    echo "expect-runs 0"
    echo "quit"
} > "$work/script.txt"
"$bin" run "$root/pipelines/ssao_toon.ron" --size "$size" --script "$work/script.txt" | grep -E "^(cpu|runs):"
