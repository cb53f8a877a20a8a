"""Small mutations of an input folder for the bad-input corpus (each returns a function of the folder)."""

from __future__ import annotations

from pathlib import Path


def _b(text) -> bytes:
    return text if isinstance(text, bytes) else text.encode("utf-8")


def sub(rel: str, old, new, count: int = 1):
    """Replace ``old`` by ``new`` (``count`` times; -1 all) in ``rel``; the text must be there."""
    def mutate(folder: Path):
        path = folder / rel
        data = path.read_bytes()
        assert _b(old) in data, f"{_b(old)!r} not in {rel}"
        path.write_bytes(data.replace(_b(old), _b(new), count))
    return mutate


def line(rel: str, number: int, new):
    """Replace line ``number`` (1-based) by ``new`` (None deletes it)."""
    def mutate(folder: Path):
        path = folder / rel
        lines = path.read_bytes().split(b"\n")
        if new is None:
            del lines[number - 1]
        else:
            lines[number - 1] = _b(new)
        path.write_bytes(b"\n".join(lines))
    return mutate


def edit_line(rel: str, number: int, function):
    """Replace line ``number`` by ``function(old_line_bytes)``."""
    def mutate(folder: Path):
        path = folder / rel
        lines = path.read_bytes().split(b"\n")
        old = lines[number - 1]
        cr = b"\r" if old.endswith(b"\r") else b""
        lines[number - 1] = _b(function(old[:len(old) - len(cr)])) + cr
        path.write_bytes(b"\n".join(lines))
    return mutate


def insert(rel: str, number: int, text):
    """Insert a line before line ``number``."""
    def mutate(folder: Path):
        path = folder / rel
        lines = path.read_bytes().split(b"\n")
        lines.insert(number - 1, _b(text))
        path.write_bytes(b"\n".join(lines))
    return mutate


def cell(rel: str, number: int, column: str, value):
    """Set the CSV cell of ``column`` on line ``number`` (header = line 1)."""
    def mutate(folder: Path):
        path = folder / rel
        lines = path.read_bytes().split(b"\n")
        header = [c.strip() for c in lines[0].decode("utf-8-sig").split(",")]
        fields = lines[number - 1].split(b",")
        fields[header.index(column)] = _b(value)
        lines[number - 1] = b",".join(fields)
        path.write_bytes(b"\n".join(lines))
    return mutate


def blank_column(rel: str, column: str):
    """Empty every cell of a CSV column (one pass)."""
    def mutate(folder: Path):
        path = folder / rel
        lines = path.read_bytes().split(b"\n")
        index = [c.strip() for c in lines[0].decode("utf-8-sig").split(",")].index(column)
        for k in range(1, len(lines)):
            if lines[k].strip():
                fields = lines[k].split(b",")
                fields[index] = b""
                lines[k] = b",".join(fields)
        path.write_bytes(b"\n".join(lines))
    return mutate


def rename_column(rel: str, old: str, new: str):
    """Rename a CSV header name (exact field match)."""
    def mutate(folder: Path):
        path = folder / rel
        head, _, rest = path.read_bytes().partition(b"\n")
        fields = head.split(b",")
        fields[fields.index(_b(old))] = _b(new)
        path.write_bytes(b",".join(fields) + b"\n" + rest)
    return mutate


def keep_lines(rel: str, count: int):
    """Keep the first ``count`` lines (header included)."""
    def mutate(folder: Path):
        path = folder / rel
        lines = path.read_bytes().split(b"\n")
        path.write_bytes(b"\n".join(lines[:count]) + b"\n")
    return mutate


def cut_in_line(rel: str, fraction: float = 0.5, *, number: int | None = None):
    """Truncate the file in the middle of a line: the last line (or line ``number``) at ``fraction``."""
    def mutate(folder: Path):
        path = folder / rel
        data = path.read_bytes().rstrip(b"\n")
        lines = data.split(b"\n")
        k = len(lines) - 1 if number is None else number - 1
        keep = lines[k][: max(1, int(len(lines[k]) * fraction))]
        keep = keep.rsplit(b",", 2)[0] if b"," in keep else keep
        path.write_bytes(b"\n".join(lines[:k] + [keep]))
    return mutate


def cut_line_fields(rel: str, number: int, fields: int):
    """Keep only the first ``fields`` fields of line ``number`` (a damaged line)."""
    def mutate(folder: Path):
        path = folder / rel
        lines = path.read_bytes().split(b"\n")
        lines[number - 1] = b",".join(lines[number - 1].split(b",")[:fields])
        path.write_bytes(b"\n".join(lines))
    return mutate


def delimiter(rel: str, new: bytes):
    """Re-write a CSV with another delimiter."""
    return sub(rel, ",", new, -1)


def prepend(rel: str, data):
    def mutate(folder: Path):
        path = folder / rel
        path.write_bytes(_b(data) + path.read_bytes())
    return mutate


def append(rel: str, data):
    def mutate(folder: Path):
        path = folder / rel
        path.write_bytes(path.read_bytes() + _b(data))
    return mutate


def write(rel: str, data):
    def mutate(folder: Path):
        (folder / rel).write_bytes(_b(data))
    return mutate


def delete(rel: str):
    def mutate(folder: Path):
        (folder / rel).unlink()
    return mutate


def crlf(rel: str):
    def mutate(folder: Path):
        path = folder / rel
        path.write_bytes(path.read_bytes().replace(b"\r\n", b"\n").replace(b"\n", b"\r\n"))
    return mutate


def chain(*mutations):
    def mutate(folder: Path):
        for m in mutations:
            m(folder)
    return mutate


def add_column(rel: str, name: str, value: str):
    """Append a column to every line of a CSV (header ``name``, rows ``value``)."""
    def mutate(folder: Path):
        path = folder / rel
        lines = path.read_bytes().rstrip(b"\n").split(b"\n")
        out = [lines[0] + b"," + _b(name)] + [ln + b"," + _b(value) for ln in lines[1:]]
        path.write_bytes(b"\n".join(out) + b"\n")
    return mutate


def swap_lines(rel: str, a: int, b: int):
    def mutate(folder: Path):
        path = folder / rel
        lines = path.read_bytes().split(b"\n")
        lines[a - 1], lines[b - 1] = lines[b - 1], lines[a - 1]
        path.write_bytes(b"\n".join(lines))
    return mutate


def nothing(folder: Path):
    """The control: no mutation."""
