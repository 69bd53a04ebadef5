OPENQASM 2.0;
include "qelib1.inc";
// a mid-circuit measurement followed by more gates on the measured qubit (collapse, then rotate)
qreg q[2];
creg first[2];
creg second[2];
h q[0];
cx q[0], q[1];
measure q -> first;
ry(pi/2) q[0];
cx q[0], q[1];
measure q -> second;
