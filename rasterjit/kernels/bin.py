"""Binning: which screen triangles touch which row band.

Owns the band size and the lists that give, for every band of ``BAND_ROWS`` image rows,
the records (screen triangles) overlapping it, in submission order. Record slots are split
into the same chunks as triangle setup, which already counted per (chunk, band) how many
records touch each band (``setup.store_lane``); a prefix sum in band-major order gives
every (band, chunk) pair its own slice, and one pass fills the slices, expanding a clipped
face's slot into its pieces where the face stands. Bands are indexed with shifts, not
division (DESIGN.md: division doubled the 4M setup time).
"""
import numpy as np

from .._jit import inline_kernel, kernel

BAND_SHIFT = 5
BAND_ROWS = 1 << BAND_SHIFT


@kernel
def bin_offsets(counts, offsets, band_start):
    """Band-major prefix sum of ``counts`` (chunks, bands) into ``offsets`` (chunks, bands);
    ``band_start`` (bands + 1) receives where each band's list begins. Returns the total."""
    n_chunks, n_bands = counts.shape
    total = 0
    for band in range(n_bands):
        band_start[band] = total
        for chunk in range(n_chunks):
            offsets[chunk, band] = total
            total += counts[chunk, band]
    band_start[n_bands] = total
    return total


@kernel
def mark_bands(band_start, touched, last, width, spans):
    """Set ``touched[band]`` for every band whose list (``band_start``) is not empty (flags
    set by earlier batches of the draw stay set); with ``last``, every touched band's span
    (``spans[band]``: columns c0, c1) becomes its whole rows, the others (1, 0): none.
    Returns how many bands have records."""
    n_bands = band_start.shape[0] - 1
    count = 0
    for band in range(n_bands):
        if band_start[band + 1] > band_start[band]:
            touched[band] = 1
            count += 1
        if last:
            spans[band, 0] = 0 if touched[band] else 1
            spans[band, 1] = width - 1 if touched[band] else 0
    return count


@kernel
def span_pixels(spans, rows):
    """Pixels in the spans (bands, 2) of bands of ``rows`` rows."""
    total = 0
    for band in range(spans.shape[0]):
        total += max(spans[band, 1] - spans[band, 0] + 1, 0) * rows
    return total


@inline_kernel
def bin_record(k, rec_box, cursor, items):
    """Append record ``k`` to the list of every band it touches."""
    for band in range(rec_box[k, 2] >> BAND_SHIFT, (rec_box[k, 3] >> BAND_SHIFT) + 1):
        band = np.uint64(band)              # unsigned: no negative-index checks
        items[np.uint64(cursor[band])] = k
        cursor[band] += 1


@kernel
def fill_bins(rec_face, rec_box, k0, k1, cursor, items):
    """Write the indices of the records in slots ``k0..k1-1`` (a chunk's slots; a clipped
    face's slot stands for its pieces) into ``items`` at ``cursor[band]`` (this chunk's row
    of the offsets, advanced as it goes)."""
    for k in range(k0, k1):
        if rec_face[k] >= 0:
            bin_record(k, rec_box, cursor, items)
        else:
            for j in range(rec_box[k, 0], rec_box[k, 0] + rec_box[k, 1]):
                bin_record(j, rec_box, cursor, items)
