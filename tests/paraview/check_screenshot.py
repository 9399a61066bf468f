#!/usr/bin/python3
"""Checks the picture gouge_open.py saved under pvbatch: the requested size, not blank (enough pixels
that differ from the white background), the grains' colours present (the cool-to-warm map's blue and
red ends, for grains spinning either way, in far more pixels than the colour bar alone holds) and the
colour bar labelled (dark text pixels beside the bar, on the right of the picture).

    /usr/bin/python3 tests/paraview/check_screenshot.py PICTURE.png WIDTH HEIGHT
"""
import sys

import numpy as np
from matplotlib import image


def main(path, width, height):
    rgb = image.imread(path)
    if rgb.dtype != np.uint8:
        rgb = np.round(rgb * 255).astype(np.int32)
    rgb = rgb[..., :3].astype(np.int32)
    problems = []
    h, w = rgb.shape[:2]
    if (w, h) != (width, height):
        problems.append(f"{path}: {w} x {h} pixels, not {width} x {height}")
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    background = (r > 245) & (g > 245) & (b > 245)
    drawn = 1.0 - background.mean()
    if drawn < 0.05:
        problems.append(f"{path}: blank ({100 * drawn:.1f} % of the pixels drawn)")
    # the colour bar stands in the right fifth of the picture: grains are counted left of it
    left = slice(0, int(0.8 * w))
    blue = ((b - r > 60) & (b > 120))[:, left].mean()
    red = ((r - b > 60) & (r > 120))[:, left].mean()
    for name, share in (("blue (spinning one way)", blue), ("red (the other way)", red)):
        if share < 0.005:
            problems.append(f"{path}: {100 * share:.2f} % of the pixels {name}: grain colours missing")
    dark = ((r < 80) & (g < 80) & (b < 80))[:, int(0.8 * w):].sum()
    if dark < 100:
        problems.append(f"{path}: {dark} dark pixels at the colour bar: no labels")
    for p in problems:
        print(p, file=sys.stderr)
    if not problems:
        print(f"{path}: {w} x {h}, {100 * drawn:.0f} % drawn, grains {100 * blue:.1f} % blue and "
              f"{100 * red:.1f} % red, {dark} label pixels at the colour bar")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3])))
