OPENQASM 2.0;
include "qelib1.inc";
// Grover search over 2 qubits for |11>: one iteration finds it with certainty
qreg q[2];
creg c[2];
h q;
cz q[0], q[1];       // oracle
h q; x q;            // diffusion
cz q[0], q[1];
x q; h q;
measure q -> c;
