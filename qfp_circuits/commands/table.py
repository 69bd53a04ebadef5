"""The plain-text tables the subcommands print: right-aligned columns under a header line.

``text_table(rows, columns)`` with each column ``(header, width, cell)``; ``cell`` is a function
``row -> str``, or ``field(key, spec)`` (``format(row[key], spec)``, "-" for None).
"""

from __future__ import annotations

__all__ = ["field", "text_table"]


def field(key: str, spec: str = "", missing: str = "-"):
    """The cell ``format(row[key], spec)``; ``missing`` where the value is None or absent."""

    def cell(row) -> str:
        value = row.get(key) if isinstance(row, dict) else getattr(row, key, None)
        return missing if value is None else format(value, spec)

    return cell


def text_table(rows, columns) -> str:
    """The header and one line per row, every cell right-aligned to its column's width."""
    lines = [" ".join(f"{header:>{width}}" for header, width, _ in columns)]
    lines += [" ".join(f"{cell(row):>{width}}" for _, width, cell in columns) for row in rows]
    return "\n".join(lines)
