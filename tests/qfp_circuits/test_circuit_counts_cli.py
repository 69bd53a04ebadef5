"""``qfpflow circuit qae|power --qasm`` exports measured circuits; ``--qasm-file F --counts`` runs a file."""

import json

from qfp_circuits.cli import main


def _export(capsys, tmp_path, *args):
    assert main(["circuit", *args, "--index-qubits", "2", "--qasm"]) == 0
    path = tmp_path / "c.qasm"
    path.write_text(capsys.readouterr().out)
    return path


def test_exported_qae_circuit_measures_the_evaluation_register(capsys, tmp_path):
    path = _export(capsys, tmp_path, "qae", "--eval-qubits", "3")
    text = path.read_text()
    assert "creg c[3];" in text and text.count("measure eval[") == 3
    argv = ["circuit", "--qasm-file", str(path), "--counts", "--shots", "300", "--seed", "5", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["shots"] == 300 and out["registers"] == ["c"] and sum(out["counts"].values()) == 300
    assert all(len(k) == 3 for k in out["counts"])
    assert main(argv) == 0
    assert json.loads(capsys.readouterr().out) == out  # seeded: the same counts


def test_exported_power_circuit_measures_the_objective_qubit(capsys, tmp_path):
    path = _export(capsys, tmp_path, "power", "--power", "2")
    assert "creg c[1];" in path.read_text()
    assert main(["circuit", "--qasm-file", str(path), "--counts", "--shots", "50", "--seed", "1"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("50 shots, seed 1")
    assert sum(int(line.split()[1]) for line in lines[1:]) == 50


def test_counts_errors_exit_2(capsys, tmp_path):
    assert main(["circuit", "bell", "--counts"]) == 2
    assert "no classical bits" in capsys.readouterr().err
    path = _export(capsys, tmp_path, "power")
    assert main(["circuit", "--qasm-file", str(path), "--counts", "--shots", "0"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("qfpflow circuit: error:") and "shots must be a positive integer, got 0" in err
