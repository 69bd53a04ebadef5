"""statevector.memory: the effective limit (cgroup v2 / v1 / MemAvailable), formatting of absurd sizes,
refusal before allocating, and each guarded path's peak model checked against measured peaks."""

import os
import time

import numpy as np
import pytest

import statevector.memory as mem
from statevector import Operator, QuantumCircuit, QuantumRegister, Statevector
from statevector.circuit import QUBIT_BOOKKEEPING_BYTES
from statevector.operator import OPERATOR_PEAK_COPIES
from statevector.state import KERNEL_OVERHEAD, PEAK_MODEL
from tests.memory_probe import CAN_MEASURE_RSS, measured_at_sizes


def _fake_proc(tmp_path, cgroup_lines, mounts, meminfo_kb=8 * 2**20):
    proc = tmp_path / "proc"
    (proc / "self").mkdir(parents=True)
    (proc / "meminfo").write_text(f"MemTotal: {2 * meminfo_kb} kB\nMemAvailable: {meminfo_kb} kB\n")
    (proc / "self" / "cgroup").write_text("".join(line + "\n" for line in cgroup_lines))
    (proc / "self" / "mountinfo").write_text("".join(
        f"{30 + i} 23 0:{30 + i} {root} {point} rw,relatime - {fstype} {fstype} rw,{opts}\n"
        for i, (root, point, fstype, opts) in enumerate(mounts)))
    return str(proc)


def _write(directory, **files):
    directory.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (directory / name.replace("_", ".", 1)).write_text(text + "\n")


def test_limit_is_meminfo_without_cgroup_limits(tmp_path):
    proc = _fake_proc(tmp_path, ["0::/"], [("/", str(tmp_path / "cg2"), "cgroup2", "")], meminfo_kb=1000)
    _write(tmp_path / "cg2", memory_max="max", memory_current="5")
    limit = mem.memory_limit(proc)
    assert limit.available == 1000 * 1024 and "MemAvailable" in limit.source


def test_cgroup_v2_limit_and_its_ancestors(tmp_path):
    cg = tmp_path / "cg2"
    proc = _fake_proc(tmp_path, ["0::/outer/inner"], [("/", str(cg), "cgroup2", "")])
    _write(cg / "outer", memory_max=str(3 << 30), memory_current=str(1 << 30))
    _write(cg / "outer" / "inner", memory_max="max", memory_current=str(1 << 30))
    limit = mem.memory_limit(proc)
    assert limit.available == 2 << 30  # the ancestor's limit minus its usage, below MemAvailable (8 GiB)
    assert "cgroup v2 memory.max = 3,221,225,472 bytes (3.0 GiB)" in limit.source
    assert str(cg / "outer") in limit.source
    _write(cg / "outer" / "inner", memory_max=str(1 << 30), memory_current=str(1 << 29))
    assert mem.memory_limit(proc).available == 1 << 29  # the tighter, innermost one wins


def test_cgroup_v1_limit_inside_a_mount_of_a_subtree(tmp_path):
    cg = tmp_path / "memory"
    mounts = [("/docker", str(cg), "cgroup", "memory"), ("/", str(tmp_path / "cpu"), "cgroup", "cpu")]
    proc = _fake_proc(tmp_path, ["5:cpu:/x", "4:memory:/docker/abc"], mounts)
    _write(cg / "abc", memory_limit_in_bytes=str(2 << 30), memory_usage_in_bytes=str(1 << 30))
    _write(cg, memory_limit_in_bytes="9223372036854771712", memory_usage_in_bytes="7")  # "unlimited"
    limit = mem.memory_limit(proc)
    assert limit.available == 1 << 30 and "cgroup v1 memory.limit_in_bytes" in limit.source


@pytest.mark.skipif(not os.path.exists("/proc/meminfo"), reason="Linux only")
def test_the_real_limit_reads_this_machine():
    limit = mem.memory_limit()
    assert limit.available > 0 and ("MemAvailable" in limit.source or "cgroup" in limit.source)
    assert mem.available_bytes() > 0


def test_formatting_absurd_sizes_never_converts_the_whole_integer():
    assert mem.format_bytes(0) == "0 bytes"
    assert mem.format_bytes(1536) == "1,536 bytes (1.5 KiB)"
    assert mem.format_bytes(48 << 30) == "51,539,607,552 bytes (48.0 GiB)"
    assert mem.format_bytes(2**100000) == "about 2^100000.0 bytes"
    assert mem.format_count(10**18) == "1,000,000,000,000,000,000"
    assert mem.format_count(10**100000) == "about 10^100000.0"
    with pytest.raises(ValueError, match="must be >= 0"):
        mem.format_bytes(-1)


def test_absurd_qubit_counts_are_refused_at_once_with_a_message():
    start = time.perf_counter()
    expect = r"100,000-qubit state needs 2 x 16 bytes x 2\^100,000 at its peak; this process may allocate"
    with pytest.raises(MemoryError, match=expect):
        Statevector(QuantumCircuit(100_000))
    with pytest.raises(MemoryError, match=r"from_label of a 100,000-qubit state needs 1.5 x 16 bytes"):
        Statevector.from_label("0" * 100_000)
    with pytest.raises(MemoryError, match=r"from_int of a 100,000-qubit state"):
        Statevector.from_int(0, 2**100_000)
    with pytest.raises(ValueError, match=r"basis index -1 out of range 0..about 10\^30103.0"):
        Statevector.from_int(-1, 2**100_000)
    with pytest.raises(MemoryError, match=r"a circuit of 1,000,000,000,000,000,000 qubits \(its per-bit "
                                          r"lists\) needs 144,000,000,000,000,000,000 bytes \(124.9 EiB\)"):
        QuantumCircuit(10**18)
    with pytest.raises(MemoryError, match=r"needs 3 x 16 bytes x 2\^1,000,000,000,000,000,000 at its peak"):
        mem.check_amplitudes(10**18, 3, "a 10^18-qubit state")
    assert time.perf_counter() - start < 1.0


def test_paths_refuse_before_allocating(monkeypatch):
    monkeypatch.setattr(mem, "memory_limit", lambda proc="/proc": mem.MemoryLimit(10 << 20, "test limit"))
    allocated = []
    for name in ("zeros", "ones", "eye", "empty"):
        real = getattr(np, name)
        monkeypatch.setattr(np, name, lambda *a, _real=real, **kw: allocated.append(a) or _real(*a, **kw))
    need = int(PEAK_MODEL["from_instruction"][0] * 16 * (1 << 20)) + KERNEL_OVERHEAD
    with pytest.raises(MemoryError, match=rf"20-qubit state needs {need:,} bytes .* 10,485,760 bytes "
                                          r"\(10.0 MiB\) \(test limit\)"):
        Statevector.from_instruction(QuantumCircuit(20))
    for build in (lambda: Statevector.from_label("0" * 20), lambda: Statevector.from_int(0, 1 << 20),
                  lambda: Operator(QuantumCircuit(10))):
        with pytest.raises(MemoryError, match="test limit"):
            build()
    assert allocated == []  # refused before any vector was allocated
    small = Statevector.from_instruction(QuantumCircuit(12))  # 12 qubits fit in 10 MiB
    monkeypatch.setattr(mem, "memory_limit", lambda proc="/proc": mem.MemoryLimit(2 << 20, "test limit"))
    big = Statevector.from_int(0, 1 << 16)  # 1 MiB: one copy fits, its evolution (3 copies) does not
    with pytest.raises(MemoryError, match="evolve of a 16-qubit"):
        big.evolve(QuantumCircuit(16))
    assert small.dim == 1 << 12
    with pytest.raises(MemoryError, match="circuit of 20,000 qubits"):
        QuantumCircuit(QuantumRegister(10_000, "a"), QuantumRegister(10_000, "b"))


def _counting_limit(monkeypatch, available):
    calls = []

    def limit(proc="/proc"):
        calls.append(proc)
        return mem.MemoryLimit(available, "test limit")

    monkeypatch.setattr(mem, "memory_limit", limit)
    return calls


def test_a_fresh_reading_serves_small_requests_only(monkeypatch):
    clock = [1000.0]
    monkeypatch.setattr(mem.time, "monotonic", lambda: clock[0])
    calls = _counting_limit(monkeypatch, 400 << 20)
    mem.check_allocation(50 << 20, "a")
    mem.check_allocation(100 << 20, "b")  # <= 1/4 of 400 MiB, 0 s later: the same reading
    assert len(calls) == 1
    mem.check_allocation(101 << 20, "c")  # above a quarter: read again
    assert len(calls) == 2
    clock[0] += mem.LIMIT_REUSE_SECONDS + 0.01
    mem.check_allocation(2 << 20, "d")  # an old reading: read again
    assert len(calls) == 3
    with pytest.raises(MemoryError, match=r"e needs 419,430,401 bytes"):
        mem.check_allocation((400 << 20) + 1, "e")  # near or over the limit: always a fresh reading
    assert len(calls) == 4


def test_a_reading_does_not_outlive_a_changed_limit_function(monkeypatch):
    """A reading taken under one memory_limit (the real one, or a test's) never answers for another."""
    _counting_limit(monkeypatch, 1 << 40)
    mem.check_allocation(8 << 20, "a")
    calls = _counting_limit(monkeypatch, 4 << 20)
    with pytest.raises(MemoryError, match="b needs 8,388,608 bytes"):
        mem.check_allocation(8 << 20, "b")
    assert len(calls) == 1


def test_cgroup_discovery_is_cached_per_process_but_limits_are_read_each_time(tmp_path):
    proc = _fake_proc(tmp_path, ["0::/job"], [("/", str(tmp_path / "cg"), "cgroup2", "")])
    _write(tmp_path / "cg" / "job", memory_max=str(1 << 30), memory_current=str(1 << 28))
    first = mem.memory_limit(proc).available
    (tmp_path / "cg" / "job" / "memory.current").write_text(str(1 << 29))
    assert (first, mem.memory_limit(proc).available) == ((1 << 30) - (1 << 28), 1 << 29)
    assert mem._cgroup_dirs_of.cache_info().hits >= 1


# ---- measured peaks ---------------------------------------------------------------------------------
SETUP = """
import numpy as np
from statevector import Operator, QuantumCircuit, Statevector
def worst_circuit(k):  # the worst kernel found: a dense 2-qubit gate whose qubits are out of order, so
    # tensordot copies its transposed input besides its output. It is measured on method="gates" (gate by
    # gate, no fusion): the fused "fast" path applies blocks without full-size temporaries (~1 copy
    # measured), so the guard's 3 copies are the worst path's, which both methods share
    qc = QuantumCircuit(k)
    qc.unitary(np.kron([[0, 1], [1, 0]], [[1, 0], [0, 1j]]), [1, 0])
    return qc
"""
CASES = {"from_label": ("'+' * {n}", "Statevector.from_label(args)"),
          "from_int": ("1 << {n}", "Statevector.from_int(5, args)"),
          "from_instruction": ("worst_circuit({n})", "Statevector.from_instruction(args, method='gates')"),
          "evolve": ("(Statevector.from_int(0, 1 << {n}), worst_circuit({n}))",
                     "args[0].evolve(args[1], method='gates')"),
          "operator": ("worst_circuit({n})", "Operator(args)"),
          "circuit": ("QuantumCircuit({n})", "args.qubits")}
#: Two sizes per path: qubits of the state (of the circuit for Operator; qubits listed for circuit).
SIZES = {"small": {"from_label": 17, "from_int": 17, "from_instruction": 17, "evolve": 17, "operator": 7,
                   "circuit": 100_000},
         "large": {"from_label": 20, "from_int": 20, "from_instruction": 20, "evolve": 20, "operator": 9,
                   "circuit": 400_000}}


def state_cases(sizes):
    """(prep, measured expression) of each path at its size, for tests.memory_probe.measure_peaks."""
    return {path: tuple(part.format(n=n) for part in CASES[path]) for path, n in sizes.items()}


def peak_model(path, n):
    if path == "circuit":
        return n * QUBIT_BOOKKEEPING_BYTES, 0
    if path == "operator":
        return mem.amplitude_bytes(2 * n, OPERATOR_PEAK_COPIES) + KERNEL_OVERHEAD, KERNEL_OVERHEAD
    copies, fixed = PEAK_MODEL[path]
    return mem.amplitude_bytes(n, copies) + fixed, fixed


@pytest.mark.skipif(not CAN_MEASURE_RSS, reason="needs Linux's /proc/self/clear_refs")
@pytest.mark.long
@pytest.mark.slow
def test_peak_model_covers_the_measured_peak_and_is_not_loose():
    """At both sizes, measured in one interpreter per measurement (the sizes in turn)."""
    for size, path, n, traced, rss in measured_at_sizes(SETUP, SIZES, state_cases):
        model, fixed = peak_model(path, n)
        # the model covers the peak seen by the allocator (tracemalloc) and by the kernel (peak RSS) ...
        assert traced <= model and rss <= model, (size, path, n, traced, rss, model)
        # ... and is no loose guess: without its fixed allowance it is within 15 % of the traced peak
        # (circuit runs: within 2x, the model keeping one spare full-size temporary, see PEAK_MODEL)
        slack = 2.0 if path in ("from_instruction", "evolve") else 1.15
        assert model - fixed <= slack * traced, (size, path, n, traced, model)
