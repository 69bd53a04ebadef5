OPENQASM 2.0;
include "qelib1.inc";
// register broadcasting: gates on whole registers, pairs of registers, and a register with a qubit
qreg a[3];
qreg b[3];
creg ca[3];
creg cb[3];
h a;
cx a, b;
rz(pi/4) b;
cz a[0], b;
h b;
measure a -> ca;
measure b -> cb;
