OPENQASM 2.0;
include "qelib1.inc";
// rccx and rc3x (Toffolis up to relative phases), computed and uncomputed around a ry
qreg q[4];
creg c[4];
h q[0]; h q[1]; h q[2];
rccx q[0], q[1], q[3];
ry(0.4) q[3];
rccx q[0], q[1], q[3];
rc3x q[0], q[1], q[2], q[3];
measure q -> c;
