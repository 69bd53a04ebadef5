OPENQASM 2.0;
include "qelib1.inc";
// hardware-efficient VQE ansatz: RY layers and a CZ chain, 4 qubits, 2 repetitions
gate layer(a, b, c, d) q0, q1, q2, q3 { ry(a) q0; ry(b) q1; ry(c) q2; ry(d) q3; cz q0, q1; cz q1, q2; cz q2, q3; }
qreg q[4];
creg c[4];
layer(0.1, -0.7, 1.3, 2.2) q[0], q[1], q[2], q[3];
layer(-1.4, 0.5, 0.9, -0.2) q[0], q[1], q[2], q[3];
ry(0.3) q[0]; ry(-0.8) q[1]; ry(1.7) q[2]; ry(0.05) q[3];
measure q -> c;
