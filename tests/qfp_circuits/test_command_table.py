"""The subcommands' shared text table (qfp_circuits/commands/table.py)."""

from dataclasses import dataclass

from qfp_circuits.commands.table import field, text_table


@dataclass
class _Row:
    p: float
    name: str
    floor: float | None


def test_text_table_aligns_formats_and_marks_missing_values():
    rows = [{"p": 1e-3, "name": "iqae", "floor": 0.0123}, {"p": 0.01, "name": "mlae", "floor": None}]
    cols = [("p2", 6, field("p", ".0e")), ("method", 7, field("name")), ("floor", 9, field("floor", ".2e")),
            ("twice", 6, lambda r: str(2 * len(r["name"])))]
    assert text_table(rows, cols).splitlines() == [
        "    p2  method     floor  twice",
        " 1e-03    iqae  1.23e-02      8",
        " 1e-02    mlae         -      8",
    ]


def test_field_reads_attributes_of_dataclass_rows():
    assert text_table([_Row(1e-4, "joint", None)], [("p", 5, field("p", ".0e")), ("f", 3, field("floor"))]) \
        .splitlines() == ["    p   f", "1e-04   -"]
