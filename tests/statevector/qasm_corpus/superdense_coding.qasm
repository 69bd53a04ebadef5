OPENQASM 2.0;
include "qelib1.inc";
// superdense coding: the sender applies Z to its half of a Bell pair, the receiver reads c = 01
qreg q[2];
creg c[2];
h q[0];
cx q[0], q[1];
z q[0];            // the message: Z, which arrives as c[0] = 1
cx q[0], q[1];
h q[0];
measure q[0] -> c[0];
measure q[1] -> c[1];
