"""1000 random 32-vertex stars filled into a 1920x1080 RGB image: rasterjit vs Pillow.

Both sides make one Python call per polygon (the real use). Throughput is counted in the
pixels our fill wrote; Pillow gets the same count (it also draws the outline, so it
writes slightly more, a little in its favour).
"""
import numpy as np
import pytest
from PIL import Image, ImageDraw

from rasterjit import bench
from rasterjit.draw import fill_polygon

W, H, N, VERTICES = 1920, 1080, 1000, 32
COLOR = (255, 128, 0)


def our_pixels(stars):
    img = np.zeros((H, W, 3), np.uint8)
    return sum(fill_polygon(img, star, COLOR) for star in stars)


@pytest.mark.benchmark(group="scanline-1000-stars")
def test_rasterjit_fill_polygon(benchmark):
    stars = bench.random_stars()
    img = np.zeros((H, W, 3), np.uint8)
    fill_polygon(img, stars[0], COLOR)  # compile / load from cache

    def run():
        for star in stars:
            fill_polygon(img, star, COLOR)

    benchmark.pedantic(run, rounds=10, iterations=1, warmup_rounds=1)
    pixels = our_pixels(stars)
    benchmark.extra_info["pixels"] = pixels
    benchmark.extra_info["pixels_per_s"] = pixels / benchmark.stats.stats.median
    benchmark.extra_info["polygons_per_s"] = N / benchmark.stats.stats.median


@pytest.mark.benchmark(group="scanline-1000-stars")
def test_pillow_polygon(benchmark):
    stars = bench.random_stars()
    flat = [star.ravel().tolist() for star in stars]
    img = Image.new("RGB", (W, H))
    draw = ImageDraw.Draw(img)

    def run():
        for xy in flat:
            draw.polygon(xy, fill=COLOR)

    benchmark.pedantic(run, rounds=10, iterations=1, warmup_rounds=1)
    pixels = our_pixels(stars)
    benchmark.extra_info["pixels"] = pixels
    benchmark.extra_info["pixels_per_s"] = pixels / benchmark.stats.stats.median
    benchmark.extra_info["polygons_per_s"] = N / benchmark.stats.stats.median
