"""One word, one meaning across the subcommands: ``--seeds`` lists seeds (``qfpflow train``), a number of
seeds is ``--num-seeds`` (``reproduce``, ``noise``), whose old ``--seeds K`` spelling still works and
warns."""

import pytest

from qfp_circuits.cli import build_parser


@pytest.mark.parametrize("argv", [["reproduce", "--quick"], ["noise"]])
def test_num_seeds_is_a_count(argv, capsys):
    args = build_parser().parse_args([*argv, "--num-seeds", "4"])
    assert args.seeds == 4
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("argv, prog", [(["reproduce", "--quick"], "qfpflow reproduce"),
                                        (["noise"], "qfpflow noise")])
def test_the_old_seeds_count_still_works_and_says_it_is_deprecated(argv, prog, capsys):
    args = build_parser().parse_args([*argv, "--seeds", "4"])
    assert args.seeds == 4
    err = capsys.readouterr().err
    assert err.startswith(f"{prog}: warning: --seeds 4 is deprecated: use --num-seeds 4")


def test_defaults_are_unchanged():
    assert build_parser().parse_args(["noise"]).seeds == 20
    assert build_parser().parse_args(["reproduce"]).seeds is None


def test_train_seeds_is_a_list():
    args = build_parser().parse_args(["train", "--agent", "random", "--seeds", "0", "2", "--out", "x"])
    assert args.seeds == [0, 2]


def test_circuit_counts_are_seeded_by_default(capsys, tmp_path):
    from qfp_circuits.cli import main

    qasm = tmp_path / "h.qasm"
    qasm.write_text('OPENQASM 2.0;\ninclude "qelib1.inc";\nqreg q[2];\ncreg c[2];\nh q;\nmeasure q -> c;\n')
    outs = []
    for extra in ([], ["--seed", "0"], ["--seed", "1"]):
        assert main(["circuit", "--qasm-file", str(qasm), "--counts", "--shots", "200", *extra]) == 0
        outs.append(capsys.readouterr().out)
    assert outs[0] == outs[1] != outs[2]
