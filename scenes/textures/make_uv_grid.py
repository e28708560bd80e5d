"""Makes uv_grid.png, the scenes' image texture: a 256x256 test grid of 8x8 cells whose
hue follows u and whose brightness follows v, with dark lines between cells and a white
dot in the bottom-left cell (uv (0, 0)), so orientation and seams show on a model.
Run from anywhere: python scenes/textures/make_uv_grid.py"""
import colorsys
import os

import numpy as np
from PIL import Image

N, CELLS = 256, 8
x = (np.arange(N) + 0.5) / N                     # u along columns
y = 1.0 - (np.arange(N) + 0.5) / N               # v up: row 0 is the top
u, v = np.meshgrid(x, y)
cell_u = np.floor(u * CELLS) / CELLS
cell_v = np.floor(v * CELLS) / CELLS
hsv = np.vectorize(colorsys.hsv_to_rgb)(cell_u, 0.65 - 0.35 * ((cell_u + cell_v) * CELLS % 2),
                                        0.45 + 0.5 * cell_v)
rgb = np.stack(hsv, -1)
line = (np.abs(u * CELLS - np.rint(u * CELLS)) < 0.04) | (np.abs(v * CELLS - np.rint(v * CELLS)) < 0.04)
rgb[line] = 0.08
dot = (u - 0.5 / CELLS) ** 2 + (v - 0.5 / CELLS) ** 2 < (0.2 / CELLS) ** 2
rgb[dot] = 1.0
out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "uv_grid.png")
Image.fromarray(np.rint(rgb * 255).astype(np.uint8)).save(out, optimize=True)
print(out)
