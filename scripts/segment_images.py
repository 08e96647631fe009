#!/usr/bin/env python3
"""Two-label segmentations (object / background) of an image pair for `gcmap morph-image --labels-a/--labels-b`.

Deterministic colour segmentation, the same rule for both images (numpy, scipy and Pillow from Debian; run with
/usr/bin/python3):
  1. each image smoothed by a 9×9 box filter, converted to CIE L*a*b* (sRGB, D65);
  2. k-means with 2 clusters on the hue (the direction of (a*, b*), a unit vector: shadowed parts of an object keep
     its hue but lose chroma) of the pixels of both images together (so the clusters mean the same in both), started
     from the pixels at the 25% and 75% quantiles of a*, 30 Lloyd iterations; the object is the cluster with the
     larger mean a* (red/orange against green);
     object pixels also need a chroma of at least --min-chroma (12: dark, grey shadows are background);
  3. per image: the object mask opened with a disk of radius --open (default 12: detaches thin parts, the apple's
     stem and the pencil under the orange), its largest 4-connected component kept, holes filled, closed with the same disk, holes filled again, its outline smoothed (Gaussian σ = --smooth, default 6, then
     thresholded at 1/2),
     and kept --margin pixels (default 24) off the image border (a figure on a ground: gcmap splits the ground
     around it into sectors; a thin strip of ground is squeezed hard by the map).
Writes A_labels.png and B_labels.png (background black, object white) into OUT.

  /usr/bin/python3 scripts/segment_images.py apple.jpg orange.jpg -o labels
"""
import argparse
from pathlib import Path

import numpy as np
from PIL import Image
from scipy import ndimage


def lab(rgb):
    c = rgb / 255.0
    c = np.where(c > 0.04045, ((c + 0.055) / 1.055) ** 2.4, c / 12.92)
    m = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]])
    xyz = c @ m.T / np.array([0.95047, 1.0, 1.08883])
    f = np.where(xyz > 216 / 24389, np.cbrt(xyz), (24389 / 27 * xyz + 16) / 116)
    return np.stack([116 * f[..., 1] - 16, 500 * (f[..., 0] - f[..., 1]), 200 * (f[..., 1] - f[..., 2])], -1)


def disk(r):
    y, x = np.mgrid[-r:r + 1, -r:r + 1]
    return x * x + y * y <= r * r


ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("a")
ap.add_argument("b")
ap.add_argument("-o", "--out", required=True)
ap.add_argument("--margin", type=int, default=24, help="object pixels stay this far from the border (default 24)")
ap.add_argument("--open", type=int, default=12, help="opening radius in pixels (default 12)")
ap.add_argument("--smooth", type=float, default=6.0, help="outline smoothing σ in pixels (default 6)")
ap.add_argument("--min-chroma", type=float, default=12.0, help="object pixels need at least this chroma (default 12)")
args = ap.parse_args()
images = [np.asarray(Image.open(p).convert("RGB"), float) for p in (args.a, args.b)]
chroma = [lab(ndimage.uniform_filter(im, (9, 9, 1)))[..., 1:].reshape(-1, 2) for im in images]
strong = [np.linalg.norm(c, axis=1) >= args.min_chroma for c in chroma]
# The hue only, as a unit vector: shadowed parts of the object keep its hue but lose chroma.
x = np.concatenate(chroma)
x = x / np.maximum(np.linalg.norm(x, axis=1, keepdims=True), 1e-6)
a_sorted = np.sort(x[:, 0])
centres = np.array([x[np.argmin(np.abs(x[:, 0] - a_sorted[int(q * (len(x) - 1))]))] for q in (0.25, 0.75)])
for _ in range(30):
    nearest = ((x[:, None, :] - centres[None]) ** 2).sum(-1).argmin(1)
    centres = np.array([x[nearest == k].mean(0) for k in range(2)])
obj = int(np.argmax(centres[:, 0]))
out = Path(args.out)
out.mkdir(parents=True, exist_ok=True)
start = 0
for index, (im, name) in enumerate(zip(images, ("A_labels.png", "B_labels.png"))):
    h, w = im.shape[:2]
    mask = ((nearest[start:start + h * w] == obj) & strong[index]).reshape(h, w)
    start += h * w
    mask = ndimage.binary_opening(mask, disk(args.open))
    comp, n = ndimage.label(mask)
    if n == 0:
        raise SystemExit(f"{name}: no object pixels")
    mask = comp == 1 + int(np.argmax(ndimage.sum(mask, comp, range(1, n + 1))))
    mask = ndimage.binary_fill_holes(mask)
    mask = ndimage.binary_fill_holes(ndimage.binary_closing(mask, disk(6)))
    # Smooth outline: the mask blurred (Gaussian, σ = --smooth pixels) and thresholded at one half.
    mask = ndimage.binary_fill_holes(ndimage.gaussian_filter(mask.astype(float), args.smooth) > 0.5)
    # Off the border (--margin pixels): the object is a label inside the background, a figure on a ground, with room
    # for the ground between it and the border (a thin strip there is squeezed hard by the map).
    m = args.margin
    mask[:m, :] = mask[-m:, :] = mask[:, :m] = mask[:, -m:] = False
    Image.fromarray((mask * 255).astype(np.uint8)).save(out / name)
    print(f"{out / name}: object {mask.mean():.1%} of {w}×{h} pixels")
hue = np.degrees(np.arctan2(centres[:, 1], centres[:, 0]))
print(f"hue of the cluster centres: background {hue[1 - obj]:.1f}°, object {hue[obj]:.1f}°")
