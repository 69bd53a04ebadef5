OPENQASM 2.0;
include "qelib1.inc";
// W state (|001> + |010> + |100>)/sqrt(3): split the amplitude with ry and ch, then move the terms
// |000>, |001>, |111> onto the three one-hot states with a Toffoli with open controls
gate ccx_open a, b, t { x a; x b; ccx a, b, t; x a; x b; }
qreg q[3];
creg c[3];
ry(1.9106332362490184) q[0];          // cos(theta/2) = 1/sqrt(3)
ch q[0], q[1];
ccx q[0], q[1], q[2];
cx q[1], q[0];
cx q[2], q[1];
ccx_open q[0], q[2], q[1];
measure q -> c;
