"""One RNG rule for the whole project: a seed (int >= 0) or a Generator; None refused everywhere."""

import numpy as np
import pytest

import qfp_circuits.rng
from statevector import DensityMatrix, QuantumCircuit, Sampler, Statevector
from statevector.noise import trajectory_counts
from statevector.rng import as_generator


def test_one_coercion():
    assert qfp_circuits.rng.as_generator is as_generator
    g = np.random.default_rng(3)
    assert as_generator(g) is g
    assert as_generator(5).random() == np.random.default_rng(5).random()
    for bad in (-1, 2.5, True, "7"):
        with pytest.raises(ValueError, match=f"int seed >= 0, got {bad!r}"):
            as_generator(bad)


def _measured():
    qc = QuantumCircuit(1, 1)
    qc.h(0)
    qc.measure(0, 0)
    return qc


@pytest.mark.parametrize("draw", [
    lambda: Sampler(),
    lambda: Statevector.from_label("+").sample_counts(10),
    lambda: Statevector.from_label("+").sample_memory(10),
    lambda: DensityMatrix.from_label("+").sample_counts(10),
    lambda: trajectory_counts(_measured(), None, 10),
], ids=["Sampler", "Statevector.sample_counts", "Statevector.sample_memory", "DensityMatrix.sample_counts",
        "trajectory_counts"])
def test_every_draw_refuses_a_missing_seed(draw):
    with pytest.raises(ValueError, match="a seed is needed .* got None"):
        draw()


def test_fresh_entropy_is_asked_for_explicitly():
    counts = Statevector.from_label("+").sample_counts(100, seed=np.random.default_rng())
    assert sum(counts.values()) == 100
    bits = Sampler(seed=np.random.default_rng()).run([_measured()], shots=50).result()[0].data.c
    assert bits.num_shots == 50
