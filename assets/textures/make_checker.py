#!/usr/bin/env python3
"""Writes assets/textures/checker.png, the albedo texture of assets/scenes/textured.ron (textured_toon.ron).

256 x 256 px, 8 x 8 squares of 32 px alternating two sRGB colours (cream (240, 220, 170) and terracotta
(190, 80, 50)), square (0, 0) at the top left cream; an RGB PNG with no gamma chunk, written with the standard
library only (zlib + struct), so it is reproducible: run `python3 assets/textures/make_checker.py` from the
repository root.
"""
import struct
import zlib
from pathlib import Path

SIZE = 256
SQUARE = 32
LIGHT = (240, 220, 170)
DARK = (190, 80, 50)


def chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def main() -> None:
    rows = bytearray()
    for y in range(SIZE):
        rows.append(0)  # filter: none
        for x in range(SIZE):
            rows.extend(LIGHT if (x // SQUARE + y // SQUARE) % 2 == 0 else DARK)
    header = struct.pack(">IIBBBBB", SIZE, SIZE, 8, 2, 0, 0, 0)  # 8-bit RGB
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(bytes(rows), 9)) + chunk(b"IEND", b"")
    out = Path(__file__).with_name("checker.png")
    out.write_bytes(png)
    print(f"wrote {out} ({len(png)} bytes)")


if __name__ == "__main__":
    main()
