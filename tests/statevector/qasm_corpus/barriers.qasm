OPENQASM 2.0;
include "qelib1.inc";
// barriers on registers, single qubits and mixtures, inside and outside gate definitions
gate fenced a, b { h a; barrier a, b; cx a, b; }
qreg q[3];
qreg r[1];
creg c[4];
fenced q[0], q[1];
barrier q;
barrier q[2], r;
x r[0];
barrier q[0], q[2], r[0];
measure q[0] -> c[0];
measure q[1] -> c[1];
measure q[2] -> c[2];
measure r[0] -> c[3];
