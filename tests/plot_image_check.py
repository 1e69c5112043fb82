"""plot_image_check.py OUT.h5 PNG [PYTHONDIR] — the map rdsph plot draws
is the field: at sample particles the picture's pixel has the colour of the
particle's value (of a near neighbour's where a particle gets under three
pixels), at the boundary between two neighbouring particles of the field it
is never the white of the background (no gaps between blocks), and a field
constant to round-off is one colour.  Prints the counts; exit 1 on any
miss."""
import sys

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
from matplotlib import colormaps  # noqa: E402
from matplotlib.colors import Normalize  # noqa: E402

sys.path.insert(0, sys.argv[3] if len(sys.argv) > 3 else "tools/python")
import rdsph.plot  # noqa: E402

path, png = sys.argv[1], sys.argv[2]
maps = rdsph.plot.draw(path, png)
pic = mpimg.imread(png)[:, :, :3]
bad = checked = gaps = 0
for mp in maps:
    img, (x0, x1, y0, y1) = mp["image"], mp["extent"]
    px0, py0, px1, py1 = mp["pixels"]
    ny, nx = img.shape
    norm = Normalize(*mp["limits"])
    cmap = colormaps[mp["cmap"]]
    rng = np.random.default_rng(7)
    on = np.argwhere(np.isfinite(img))
    for j, i in on[rng.choice(len(on), min(200, len(on)), replace=False)]:
        # the centre of particle (i, j) in the picture
        u = px0 + (i + 0.5) / nx * (px1 - px0)
        w = py1 - (j + 0.5) / ny * (py1 - py0)
        if min(u - px0, px1 - u, w - py0, py1 - w) < 3:
            continue  # the axes' frame is drawn over the map's edge
        # blocks of a few pixels: the pixel is the particle's colour; below
        # three pixels a particle, a pixel next to it has the colour of one
        # of its near neighbours
        small = (px1 - px0) / nx < 3
        r = 2 if small else 0
        near = img[max(j - r, 0):j + r + 1, max(i - r, 0):i + r + 1]
        near = near[np.isfinite(near)]
        want = np.array([cmap(norm(q))[:3] for q in near])
        q = 1 if small else 0
        got = pic[int(w) - q:int(w) + q + 1, int(u) - q:int(u) + q + 1].reshape(-1, 3)
        checked += 1
        dist = np.abs(want[None, :, :] - got[:, None, :]).max(axis=2)
        if dist.min() > 2.5 / 255:
            bad += 1
            if bad <= 5:
                print(f"# {mp['field']}: particle ({i}, {j}) value {img[j, i]:.6g}: pixel "
                      f"{got[0]} expected {want[0]}")
        # the boundary with the right-hand neighbour, where both are drawn
        if i + 1 < nx and np.isfinite(img[j, i + 1]):
            ub = px0 + (i + 1.0) / nx * (px1 - px0)
            if np.all(pic[int(w), int(round(ub))] > 0.99):
                gaps += 1
print(f"# {checked} sample particles, {bad} with another colour, {gaps} white gaps between "
      f"neighbours; {len(maps)} maps")
sys.exit(1 if bad or gaps or not checked else 0)
