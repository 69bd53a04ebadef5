OPENQASM 2.0;
include "qelib1.inc";
// Shor's nine-qubit code: encoder, then its inverse; the logical qubit returns to q[0]
gate enc3 a, b, c { cx a, b; cx a, c; }
qreg q[9];
creg c[9];
rx(0.77) q[0];
cx q[0], q[3];
cx q[0], q[6];
h q[0]; h q[3]; h q[6];
enc3 q[0], q[1], q[2];
enc3 q[3], q[4], q[5];
enc3 q[6], q[7], q[8];
barrier q;
enc3 q[6], q[7], q[8];
enc3 q[3], q[4], q[5];
enc3 q[0], q[1], q[2];
h q[0]; h q[3]; h q[6];
cx q[0], q[6];
cx q[0], q[3];
measure q -> c;
