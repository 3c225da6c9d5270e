#!/usr/bin/env python3
"""Writes assets/luts/teal_orange.cube, the 3D LUT of pipelines/lut_grade.ron: a "teal and orange" grade.

9 x 9 x 9 entries (the `.cube` text format: red changes fastest, then green, then blue), each the input colour c
(0..1 per channel at index / 8) through a mild S-curve (c + 0.4 (smoothstep(c) - c)), then pushed towards teal
(-0.06, 0.02, 0.08) in the shadows and orange (0.08, 0.02, -0.07) in the highlights by its Rec. 709 luminance,
clamped to [0, 1], six decimals. Standard library only; run `python3 assets/luts/make_teal_orange.py` from the
repository root.
"""
from pathlib import Path

N = 9
TEAL = (-0.06, 0.02, 0.08)
ORANGE = (0.08, 0.02, -0.07)


def grade(c):
    curved = [x + 0.4 * (x * x * (3.0 - 2.0 * x) - x) for x in c]
    lum = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
    return [min(1.0, max(0.0, x + (1.0 - lum) * t + lum * o)) for x, t, o in zip(curved, TEAL, ORANGE)]


def main() -> None:
    lines = ['TITLE "teal_orange"', "# pipewright: assets/luts/make_teal_orange.py", f"LUT_3D_SIZE {N}"]
    for b in range(N):
        for g in range(N):
            for r in range(N):
                out = grade([r / (N - 1), g / (N - 1), b / (N - 1)])
                lines.append(" ".join(f"{x:.6f}" for x in out))
    Path("assets/luts/teal_orange.cube").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
