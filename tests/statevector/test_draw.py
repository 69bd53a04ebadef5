"""Text drawings: glyphs, layout (2 n + 1 rows), spanning boxes, folding, and one golden drawing."""

import numpy as np
import pytest

from statevector import QuantumCircuit, QuantumRegister
from statevector.draw import draw_text, format_param

GOLDEN = """\
        ┌───┐        ┌────────┐    ░ ┌────────────────────────┐
q_0: ───┤ H ├─────■──┤ P(π/2) ├────░─┤1                       ├
        └───┘   ┌─┴─┐└────┬───┘    ░ │                        │
q_1: ───────────┤ X ├─────┼─────X──░─┤0 Ucry(0.1,0.2,0.3,0.4) ├
     ┌─────────┐└───┘     │     │  ░ │                        │
q_2: ┤ Ry(0.3) ├──────────■─────X──░─┤2                       ├
     └─────────┘                   ░ └────────────────────────┘"""


def _bell():
    qc = QuantumCircuit(2)
    qc.h(0)
    qc.cx(0, 1)
    return qc


def test_bell():
    text = _bell().draw()
    assert "┤ H ├" in text and "■" in text and "┤ X ├" in text
    lines = text.splitlines()
    assert len(lines) == 2 * 2 + 1
    assert lines[1].startswith("q_0: ") and lines[3].startswith("q_1: ")
    assert lines[2].index("┴") == lines[1].index("■")  # the connector sits under the control
    assert str(_bell()) == text


def test_golden():
    qc = QuantumCircuit(3)
    qc.h(0)
    qc.cx(0, 1)
    qc.ry(0.3, 2)
    qc.cp(np.pi / 2, 2, 0)
    qc.swap(1, 2)
    qc.barrier()
    qc.ucry([0.1, 0.2, 0.3, 0.4], [0, 2], 1)
    assert draw_text(qc) == GOLDEN


@pytest.mark.parametrize("n", [1, 2, 5])
def test_rows_per_wire_and_equal_widths(n):
    qc = QuantumCircuit(n)
    qc.h(range(n))
    if n > 1:
        qc.cx(0, n - 1)
    lines = draw_text(qc, fold=None).splitlines()
    assert len(lines) == 2 * n + 1
    assert len({len(line) for line in lines}) == 1


def test_layers_are_greedy():
    qc = QuantumCircuit(3)
    qc.h(0)
    qc.h(2)  # same layer as h(0)
    qc.x(0)
    lines = draw_text(qc).splitlines()
    assert lines[1].index("H") == lines[5].index("H")
    assert lines[1].index("X") > lines[1].index("H")


def test_open_control_and_swap():
    qc = QuantumCircuit(3)
    qc.cx(2, 0, ctrl_state=0)
    qc.cswap(1, 0, 2)
    lines = qc.draw().splitlines()
    assert "o" in lines[5] and lines[1].count("X") == 2 and lines[5].count("X") == 1
    assert "■" in lines[3]


def test_multi_qubit_boxes_span_their_wires():
    qc = QuantumCircuit(4)
    qc.unitary(np.eye(8), [3, 0, 1], label="U3")
    qc.diagonal([1, 1j, -1, -1j], [1, 2])
    qc.ucry([0.1, 0.2], [3], 0)
    lines = draw_text(qc).splitlines()
    col = lines[1].index("┤")
    for r in range(1, 8):  # the unitary box covers wires 0..3 (rows 1..7) in one column
        assert lines[r][col] in "┤│", (r, lines[r])
    assert lines[0][col] == "┌" and lines[8][col] == "└"
    assert lines[1][col + 1] == "1" and lines[3][col + 1] == "2" and lines[7][col + 1] == "0"
    assert "U3" in lines[3]
    assert "Diagonal" in "".join(lines[3:6])
    assert "Ucry(0.1,0.2)" in "".join(lines)


def test_circuit_gates_powers_and_controls():
    sub = QuantumCircuit(2, name="oracle")
    sub.h(0)
    sub.cz(0, 1)
    qc = QuantumCircuit(4)
    qc.append(sub.to_gate(label="Q"), [1, 2])
    qc.append(sub.to_gate(label="Q").power(4), [1, 2])
    qc.compose(sub.power(3).control(2), [0, 3, 1, 2], inplace=True)
    text = draw_text(qc, fold=-1)
    assert "Q^4" in text and "oracle^3" in text
    lines = text.splitlines()
    assert lines[1].count("■") == 1 and lines[7].count("■") == 1


def test_registers_label_wires():
    qc = QuantumCircuit(QuantumRegister(1, "a"), QuantumRegister(2, "anc"))
    qc.x(1)
    lines = qc.draw().splitlines()
    assert lines[1].startswith("  a_0: ") and lines[3].startswith("anc_0: ")
    assert lines[5].startswith("anc_1: ")


def test_fold():
    qc = QuantumCircuit(2)
    for _ in range(40):
        qc.h(0)
        qc.cx(0, 1)
    folded = draw_text(qc, fold=50).splitlines()
    assert max(len(line) for line in folded) <= 50
    assert len(folded) % 5 == 0 and len(folded) > 5
    assert folded[1].endswith("»") and folded[6].startswith("«q_0: ")
    default = qc.draw().splitlines()
    assert max(len(line) for line in default) <= 80 and len(default) > 5
    for no_fold in (None, -1):
        assert len(draw_text(qc, fold=no_fold).splitlines()) == 5
    with pytest.raises(ValueError, match="got 0"):
        draw_text(qc, fold=0)


def test_parameter_formatting():
    assert format_param(np.pi / 2) == "π/2"
    assert format_param(-3 * np.pi / 4) == "-3π/4"
    assert format_param(2 * np.pi) == "2π"
    assert format_param(0.123456) == "0.1235"
    assert format_param(0) == "0"
    qc = QuantumCircuit(1)
    qc.u(np.pi, 0.5, -np.pi / 3, 0)
    assert "U(π,0.5,-π/3)" in qc.draw()


def test_empty_circuits():
    assert draw_text(QuantumCircuit(0)) == ""
    lines = draw_text(QuantumCircuit(2)).splitlines()
    assert len(lines) == 5 and lines[1].startswith("q_0:")
    with pytest.raises(ValueError, match="output='text'"):
        QuantumCircuit(1).draw(output="mpl")


MEASURED = """\
     ┌───┐┌───┐
q_0: ┤ H ├┤ M ├─────────────────
     └───┘└─╥─┘┌─────┐┌───┐┌───┐
q_1: ───────╫──┤ |0> ├┤ X ├┤ M ├
            ║  └─────┘└─╥─┘└─╥─┘
c: 2/═══════╩═══════════■════╩══
            0          0x1   1"""


def test_classical_register_wires_measure_reset_and_condition():
    qc = QuantumCircuit(2, 2)
    qc.h(0)
    qc.measure(0, 0)
    qc.reset(1)
    qc.x(1).c_if(qc.cregs[0], 1)
    qc.measure(1, 1)
    assert [line.rstrip() for line in draw_text(qc).splitlines()] == MEASURED.splitlines()
    lines = draw_text(qc).splitlines()
    assert len(lines) == 2 * (2 + 1) + 1


def test_the_cell_bound_covers_every_corpus_drawing_and_refuses_a_huge_one_at_once():
    import time
    from pathlib import Path

    from statevector.draw import MAX_DRAW_CELLS, drawing_cells
    from statevector.qasm2 import loads

    for path in sorted((Path(__file__).parent / "qasm_corpus").glob("*.qasm")):
        qc = loads(path.read_text())
        assert drawing_cells(qc) >= len(draw_text(qc, fold=None)), path.name
    wide = QuantumCircuit(10_000)
    for _ in range(2_000):
        wide.cx(0, 9_999)  # each connector spans every wire
    start = time.perf_counter()
    with pytest.raises(ValueError, match=r"would build at least [\d,]+ character cells; at most 20,000,000"):
        wide.draw()
    assert time.perf_counter() - start < 5.0 and MAX_DRAW_CELLS == 2 * 10**7
