"""Vendor a Cornell Grasping Dataset folder into data/cornell/ at half resolution.

    python scripts/vendor_cornell.py ../shared/data/cornell_01 01

Images are downscaled 2x (640x480 -> 320x240, area interpolation) and the rectangle corners
halved, keeping Cornell's layout and file names (NaN rows are kept as they are: the reader
skips them); point clouds are not copied. data/cornell/PROVENANCE.md holds the provenance.
"""

import sys
from pathlib import Path

import cv2

ROOT = Path(__file__).resolve().parent.parent


def main(source: str, folder: str, scale: float = 0.5) -> None:
    src, dst = Path(source), ROOT / "data" / "cornell" / folder
    dst.mkdir(parents=True, exist_ok=True)
    for png in sorted(src.glob("pcd*r.png")):
        img = cv2.imread(str(png), cv2.IMREAD_COLOR)
        small = cv2.resize(img, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
        cv2.imwrite(str(dst / png.name), small, [cv2.IMWRITE_PNG_COMPRESSION, 9])
        for kind in ("cpos", "cneg"):
            rect = png.with_name(png.name.replace("r.png", f"{kind}.txt"))
            if rect.is_file():
                lines = []
                for line in rect.read_text().splitlines():
                    parts = line.split()
                    if len(parts) == 2:
                        lines.append(" ".join(f"{float(v) * scale:.3f}" if v.lower() != "nan" else "NaN" for v in parts))
                (dst / rect.name).write_text("\n".join(lines) + "\n")
    print(f"{dst}: {len(list(dst.glob('pcd*r.png')))} images")


if __name__ == "__main__":
    main(*sys.argv[1:3])
