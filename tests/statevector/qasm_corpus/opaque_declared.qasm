OPENQASM 2.0;
include "qelib1.inc";
// an opaque gate may be declared (hardware calibrations) and is simply not applied
opaque calib(theta) a, b;
qreg q[2];
creg c[2];
h q[0];
cx q[0], q[1];
measure q -> c;
