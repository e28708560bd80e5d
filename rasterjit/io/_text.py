"""Vectorized text scanning for the line-based mesh formats (OBJ, OFF, ASCII STL).

Owns :class:`TextLines`: the whole file as one uint8 array, split into lines with NumPy
(no Python loop over lines), keyword matching on each line's first word, gathering the
content of selected lines into one buffer, counting whitespace-separated tokens per line and
converting the numbers with ``np.fromstring``; and :func:`text_bytes`, the encoding check
every text format runs first (empty files, UTF-8 byte-order marks, UTF-16/32 text, binary
data). Python loops run only on the error path (to name the offending line). Does not know
any format's grammar.
"""
import numpy as np

from ..errors import MeshFileError

SPACE, NEWLINE, HASH = 32, 10, 35
_WS_TABLE = bytes.maketrans(b"\t\v\f", b"   ")
UTF8_BOM = b"\xef\xbb\xbf"
_PRINTABLE = bytes(range(32, 127)) + b"\t\n\r"
_WIDE_BOMS = (b"\xff\xfe", b"\xfe\xff")


def text_bytes(path, data, what, binary_ok=False):
    """``data`` checked as the bytes of a text file (ASCII or UTF-8) of format ``what``,
    without a UTF-8 byte-order mark. MeshFileError for an empty file, UTF-16/32 text and
    (unless ``binary_ok``) binary data: NUL bytes in the first 4 KiB."""
    if data.startswith(UTF8_BOM):
        data = data[len(UTF8_BOM):]
    if not data[:4096].strip() and not data.strip():
        raise MeshFileError(f"{path}: empty file (no {what} data)", path=path)
    head = data[:4096]
    if b"\0" in head:
        if head.startswith(_WIDE_BOMS) or _wide_text(head[:512]):
            raise MeshFileError(f"{path}: the file is UTF-16 or UTF-32 text; {what} files are "
                                f"read as ASCII/UTF-8 (re-save it as UTF-8)", path=path)
        if binary_ok:
            return data
        raise MeshFileError(f"{path}: not an {what} text file (contains NUL bytes: binary "
                            f"data?)", path=path)
    return data


def _wide_text(head):
    """True when ``head`` looks like ASCII text in UTF-16/32: nearly every byte of one parity
    is NUL, while the other parity holds mostly printable ASCII."""
    halves = sorted((head[k::2] for k in (0, 1)), key=lambda half: half.count(0))
    text, zeros = halves
    if not text or zeros.count(0) < 0.9 * len(zeros):
        return False
    printable = len(text) - len(text.translate(None, _PRINTABLE))
    return printable >= 0.4 * len(text)          # UTF-32 puts NULs in half of these too


class TextLines:
    """The lines of a text file, with leading whitespace skipped and ``#`` comments blanked.

    ``first[i]`` is the offset of line i's first non-blank byte (or its newline), ``end[i]``
    the offset of its terminating newline; line numbers in messages are ``i + 1``.
    """

    def __init__(self, data, comments=True):
        data = data.replace(b"\r\n", b"\n").replace(b"\r", b"\n").translate(_WS_TABLE)
        data = data.replace(b"\\\n", b"  ")
        if not data.endswith(b"\n"):
            data += b"\n"
        buf = np.frombuffer(data + b"\n\n\n\n", dtype=np.uint8).copy()
        self.n_bytes = len(data)
        self.end = np.flatnonzero(buf[:self.n_bytes] == NEWLINE)
        start = np.empty_like(self.end)
        start[0] = 0
        start[1:] = self.end[:-1] + 1
        self.start = start
        self.buf = buf
        if comments and data.find(b"#") >= 0:
            self._blank_comments()
        self.first = self._skip_blanks(start)

    def _skip_blanks(self, start):
        first = start.copy()
        indented = np.flatnonzero(self.buf[first] == SPACE)
        if indented.size:
            solid = np.flatnonzero(self.buf != SPACE)      # includes the newlines
            first[indented] = solid[np.searchsorted(solid, first[indented])]
        return first

    def _blank_comments(self):
        """Blank every byte from a '#' to the end of its line."""
        hashes = np.flatnonzero(self.buf[:self.n_bytes] == HASH)
        line = np.searchsorted(self.end, hashes)
        keep = np.ones(hashes.size, dtype=bool)
        keep[1:] = line[1:] != line[:-1]               # first '#' of each line only
        hashes, line = hashes[keep], line[keep]
        self.buf[_span_mask(hashes, self.end[line], self.buf.size)] = SPACE

    @property
    def n_lines(self):
        return self.end.size

    def keyword(self, word):
        """Bool mask of lines whose first word is exactly ``word`` (bytes)."""
        ok = np.ones(self.n_lines, dtype=bool)
        for j, ch in enumerate(word):
            ok &= self.buf[np.minimum(self.first + j, self.buf.size - 1)] == ch
        after = self.buf[np.minimum(self.first + len(word), self.buf.size - 1)]
        return ok & ((after == SPACE) | (after == NEWLINE))

    def nonblank(self):
        """Bool mask of lines holding anything besides blanks and comments."""
        return self.buf[self.first] != NEWLINE

    def gather(self, lines, skip=0):
        """One uint8 buffer holding, for each selected line (index array), its bytes from
        ``first + skip`` to and including its newline."""
        lines = np.asarray(lines)
        lo = np.minimum(self.first[lines] + skip, self.end[lines])
        hi = self.end[lines] + 1
        return self.buf[_span_mask(lo, hi, self.buf.size)]

    def line_text(self, i):
        return bytes(self.buf[self.first[i]:self.end[i]]).decode("utf-8", "replace").strip()


def _span_mask(lo, hi, size):
    """Bool mask of length ``size``, True on the sorted disjoint spans [lo[i], hi[i])."""
    edges = np.empty(2 * lo.size + 2, dtype=np.int64)
    edges[0], edges[-1] = 0, size
    edges[1:-1:2], edges[2:-1:2] = lo, hi
    pattern = np.zeros(edges.size - 1, dtype=bool)
    pattern[1::2] = True
    return np.repeat(pattern, np.diff(edges))


def token_counts(sub, n_lines):
    """Whitespace-separated tokens on each newline-terminated line of ``sub``."""
    if sub.size == 0:
        return np.zeros(n_lines, dtype=np.int64)
    blank = (sub == SPACE) | (sub == NEWLINE)
    starts = ~blank
    starts[1:] &= blank[:-1]
    line_of = np.searchsorted(np.flatnonzero(sub == NEWLINE), np.flatnonzero(starts))
    return np.bincount(line_of, minlength=n_lines)[:n_lines]


def token_starts(sub):
    """Offsets in ``sub`` where a token begins."""
    blank = (sub == SPACE) | (sub == NEWLINE)
    starts = ~blank
    starts[1:] &= blank[:-1]
    return starts


def numbers(sub, dtype=np.float64):
    """All whitespace-separated numbers in ``sub``, or None if some token is not a number."""
    try:
        values = np.fromstring(sub.tobytes(), dtype=dtype, sep=" ")
    except ValueError:
        return None
    if values.size == 1 and not (sub > SPACE).any():   # fromstring reads blanks as -1 or 0
        return values[:0]
    return values


def first_bad_line(lines, text, parse):
    """The first line (index into ``lines``) whose tokens ``parse`` rejects, or None."""
    for k, i in enumerate(np.asarray(lines)):
        try:
            for tok in text.line_text(i).split()[1:]:
                parse(tok)
        except ValueError:
            return k
    return None


def at_line(number):
    """``", line N"`` for a message, or "" when the line is unknown (None)."""
    return "" if number is None else f", line {number}"
