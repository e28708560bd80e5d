"""100k random ~50 px lines on a 1920x1080 RGB image: rasterjit vs a Python loop over Pillow."""
import numpy as np
import pytest
from PIL import Image, ImageDraw

from rasterjit import bench
from rasterjit.draw import lines

W, H, N, LENGTH = 1920, 1080, 100_000, 50


@pytest.mark.benchmark(group="lines-100k")
def test_rasterjit_lines(benchmark):
    segs = bench.random_segments()
    img = np.zeros((H, W, 3), np.uint8)
    lines(img, segs[:10], (255, 255, 255))  # compile / load from cache
    benchmark(lines, img, segs, (255, 255, 255))
    benchmark.extra_info["lines_per_s"] = N / benchmark.stats.stats.median


@pytest.mark.benchmark(group="lines-100k")
def test_pillow_line_loop(benchmark):
    segs = bench.random_segments().tolist()
    img = Image.new("RGB", (W, H))
    draw = ImageDraw.Draw(img)

    def run():
        for x0, y0, x1, y1 in segs:
            draw.line((x0, y0, x1, y1), fill=(255, 255, 255))

    benchmark.pedantic(run, rounds=5, iterations=1, warmup_rounds=1)
    benchmark.extra_info["lines_per_s"] = N / benchmark.stats.stats.median
