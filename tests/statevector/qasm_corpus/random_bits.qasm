OPENQASM 2.0;
include "qelib1.inc";
// a biased quantum random number generator: u3 rotations of different angles
qreg q[4];
creg bits[4];
u3(pi/2, 0, 0) q[0];
u3(pi/3, 0, 0) q[1];
u3(pi/4, 0, 0) q[2];
u3(2*pi/3, 0, 0) q[3];
measure q -> bits;
