OPENQASM 2.0;
include "qelib1.inc";
// the multi-controlled gates of Qiskit's qelib1: c3x, c3sqrtx, c4x on a superposition
qreg q[5];
creg c[5];
h q[0]; h q[1]; h q[2]; h q[3];
c3x q[0], q[1], q[2], q[4];
c3sqrtx q[1], q[2], q[3], q[0];
c4x q[0], q[1], q[2], q[3], q[4];
measure q -> c;
