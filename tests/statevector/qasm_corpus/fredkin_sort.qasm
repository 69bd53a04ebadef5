OPENQASM 2.0;
include "qelib1.inc";
// Fredkin gates as a comparator network on superposed data
qreg q[4];
creg c[4];
h q[0];
ry(1.0) q[1];
ry(2.0) q[2];
x q[3];
cswap q[0], q[1], q[2];
cswap q[1], q[2], q[3];
cswap q[3], q[0], q[1];
measure q -> c;
