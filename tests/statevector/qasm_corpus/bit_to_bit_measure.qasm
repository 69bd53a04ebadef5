OPENQASM 2.0;
include "qelib1.inc";
// measurements into scattered bits of a register, some bits never written (they read 0)
qreg q[3];
creg c[5];
x q[0];
h q[1];
cx q[1], q[2];
measure q[0] -> c[4];
measure q[1] -> c[0];
measure q[2] -> c[2];
