"""Scripts and helpers the cluster tests share."""

from __future__ import annotations

from pathlib import Path

# Lit, shaded, with numbered stills: 12 frames of 60x60.
SPIN = """screen 60 60
frames 12 basename spin
vary k 0 11 0 1
shading phong
light l1 0.5 0.75 1 255 200 150
push move 30 30 0 rotate y 360 k rotate x 30 torus 0 0 0 6 18 pop
save stills/s.png
"""

# Slow enough (a few hundred ms a frame on a busy machine) to act while it renders.
SLOW = """screen 240 240
frames 24 basename slow
vary k 0 23 0 1
shading phong
push move 120 120 0 rotate y 360 k rotate x 30 torus 0 0 0 30 80 sphere 0 0 0 50 pop
"""


def files_of(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


def stamps(folder: Path) -> dict[str, tuple[int, int]]:
    """Each frame file's (inode, mtime): a file written again gets a new inode (rename)."""
    return {p.name: (p.stat().st_ino, p.stat().st_mtime_ns)
            for p in sorted((folder / "anim").glob("*.png"))}
