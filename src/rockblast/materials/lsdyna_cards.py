"""LS-DYNA keyword files read into blocks of named fields (the cards rockblast imports).

Fixed 10-character fields or comma-separated free format, ``$`` comments, optional
``_TITLE`` lines; card layouts follow the LS-DYNA Keyword Manual, vol. II. Cards of other
keywords are kept as "skipped" (keyword, line, first field), so that an import can name
what it did not read.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from rockblast.errors import InputError

_RHT_CARDS = [
    ["MID", "RO", "SHEAR", "ONEMPA", "EPSF", "B0", "B1", "T1"],
    ["A", "N", "FC", "FS*", "FT*", "Q0", "B", "T2"],
    ["E0C", "E0T", "EC", "ET", "BETAC", "BETAT", "PTF"],
    ["GC*", "GT*", "XI", "D1", "D2", "EPM", "AF", "NF"],
    ["GAMMA", "A1", "A2", "A3", "PEL", "PCO", "NP", "ALPHA"],
]
CARDS = {
    "MAT_HIGH_EXPLOSIVE_BURN": [["MID", "RO", "D", "PCJ", "BETA", "K", "G", "SIGY"]],
    "EOS_JWL": [["EOSID", "A", "B", "R1", "R2", "OMEG", "E0", "V0"]],
    "MAT_RHT": _RHT_CARDS,
    "MAT_ELASTIC": [["MID", "RO", "E", "PR", "DA", "DB", "K"]],
    "MAT_SOIL_AND_FOAM": [
        ["MID", "RO", "G", "BULK", "A0", "A1", "A2", "PC"],
        ["VCR", "REF", "LCID"],
        [f"EPS{i}" for i in range(1, 9)],
        ["EPS9", "EPS10"],
        [f"P{i}" for i in range(1, 9)],
        ["P9", "P10"],
    ],
    "PART": [["PID", "SECID", "MID", "EOSID", "HGID", "GRAV", "ADPOPT", "TMID"]],
}
ALIASES = {
    "MAT_008": "MAT_HIGH_EXPLOSIVE_BURN",
    "EOS_002": "EOS_JWL",
    "MAT_272": "MAT_RHT",
    "MAT_001": "MAT_ELASTIC",
    "MAT_005": "MAT_SOIL_AND_FOAM",
}
_IDS = {"MID", "EOSID", "PID", "SECID", "HGID", "TMID", "LCID"}


@dataclass
class Block:
    """One keyword block: its name (without options), title and fields by name."""

    keyword: str
    title: str = ""
    fields: dict = field(default_factory=dict)
    line: int = 0


def _split(line: str) -> list[str | None]:
    """Fields of one data line: comma-separated free format or 10-character columns."""
    parts = line.split(",") if "," in line else [line[i : i + 10] for i in range(0, 80, 10)]
    return [p.strip() or None for p in parts]


def _number(text: str, where: str) -> float:
    try:
        x = float(re.sub(r"[dD]", "e", text))
    except ValueError:
        raise InputError(where, text, "not a number") from None
    if not math.isfinite(x):  # "1e400" reads as inf, "nan" as nan
        raise InputError(where, text, "must be a finite number")
    return x


# Keywords that hold no model data: not worth a "skipped" note.
_STRUCTURE = {"KEYWORD", "END", "TITLE"}


def read_keyword_file(path) -> list[Block]:
    """Blocks of the supported keywords in a keyword file (others are skipped)."""
    return scan_keyword_file(path)[0]


def scan_keyword_file(path) -> tuple[list[Block], list[dict]]:
    """(blocks of the supported keywords, the skipped cards): each skipped card as
    ``{"keyword", "line", "id"}`` (``id``: its first field, e.g. the MID, or None)."""
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    except FileNotFoundError:
        raise InputError("cards", str(path), "file not found") from None
    blocks: list[Block] = []
    skipped: list[dict] = []
    current, data = None, []

    def close():
        if current is None:
            return
        block = _parse_block(current, data, path)
        if block is not None:
            blocks.append(block)
        elif current[0].removesuffix("_TITLE") not in _STRUCTURE:
            first = _split(data[0][1])[0] if data and not current[0].endswith("_TITLE") else None
            skipped.append({"keyword": current[0], "line": current[1], "id": first})

    for no, raw in enumerate(lines, 1):
        if raw.startswith("$"):
            continue  # a blank line inside a block is a card of defaults, as in LS-DYNA
        if raw.startswith("*"):
            close()
            current, data = (raw.strip().split()[0][1:].upper(), no), []
        elif current is not None:
            data.append((no, raw.rstrip()))
    close()
    return blocks, skipped


def _parse_block(head, data, path) -> Block | None:
    name, line_no = head
    title = name.endswith("_TITLE")
    key = name.removesuffix("_TITLE")
    key = ALIASES.get(key, key)
    if key not in CARDS:
        return None
    block = Block(key, line=line_no)
    if (title or key == "PART") and data:
        block.title = data[0][1].strip()
        data = data[1:]
    for names, (no, text) in zip(CARDS[key], data, strict=False):
        for fname, value in zip(names, _split(text), strict=False):
            if value is None:
                continue
            where = f"{path.name}:{no}: *{key}.{fname}"
            block.fields[fname] = value if fname in _IDS else _number(value, where)
    return block
