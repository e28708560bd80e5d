"""PLY record walks: where each property of each record starts when lists make records vary.

Owns the two sequential scans the PLY reader cannot vectorize: over the bytes of a binary
element and over the number tokens of an ASCII element. Both fill an offsets array (start of
each property of each record) and a counts array (list lengths; 1 for scalars) and return the
end position, or a negative code for truncated data or a bad list count. They never read past
the buffer. Decoding the values is left to NumPy in ``rasterjit.io.ply``.
Algorithm: the PLY format (Turk 1994, "The PLY polygon file format"): a record is its
properties in header order; a list is a count followed by that many items.
"""
import numpy as np

from .._jit import kernel

TRUNCATED = -1
BAD_COUNT = -2


@kernel
def _read_count(buf, pos, size, signed, big_endian):
    """The unsigned/signed integer of ``size`` (1, 2 or 4) bytes at buf[pos]."""
    value = np.int64(0)
    for j in range(size):
        b = np.int64(buf[pos + (size - 1 - j if big_endian == 0 else j)])
        value = (value << 8) | b
    if signed != 0 and value >= (np.int64(1) << (8 * size - 1)):
        value -= np.int64(1) << (8 * size)
    return value


@kernel
def binary_record_offsets(buf, pos, n_records, scalar_size, count_size, count_signed,
                          big_endian, offsets, counts):
    """Walk ``n_records`` binary records from byte ``pos``. Property p is a scalar of
    ``scalar_size[p]`` bytes when ``count_size[p] == 0``, else a list whose count has
    ``count_size[p]`` bytes and whose items have ``scalar_size[p]`` bytes. Fills
    offsets[r, p] (first byte of the value or of the list's items) and counts[r, p]."""
    n = buf.size
    n_props = scalar_size.size
    for r in range(n_records):
        for p in range(n_props):
            c = np.int64(1)
            if count_size[p] > 0:
                if pos + count_size[p] > n:
                    return TRUNCATED
                c = _read_count(buf, pos, count_size[p], count_signed[p], big_endian)
                if c < 0:
                    return BAD_COUNT
                pos += count_size[p]
            if c > (n - pos) // scalar_size[p]:
                return TRUNCATED
            offsets[r, p] = pos
            counts[r, p] = c
            pos += c * scalar_size[p]
    return pos


@kernel
def ascii_record_offsets(tokens, pos, n_records, count_max, offsets, counts):
    """Walk ``n_records`` ASCII records from token ``pos``: a scalar (``count_max[p]`` 0)
    takes one token, a list one count token plus that many; a count is a whole number from
    0 to ``count_max[p]`` (what its type holds). Fills offsets[r, p] (first value token) and
    counts."""
    n = tokens.size
    n_props = count_max.size
    for r in range(n_records):
        for p in range(n_props):
            c = np.int64(1)
            if count_max[p] != 0:
                if pos >= n:
                    return TRUNCATED
                t = tokens[pos]
                if not (t >= 0.0 and t <= count_max[p]) or t != np.floor(t):
                    return BAD_COUNT
                c = np.int64(t)
                pos += 1
            if c > n - pos:
                return TRUNCATED
            offsets[r, p] = pos
            counts[r, p] = c
            pos += c
    return pos
