OPENQASM 2.0;
include "qelib1.inc";
// swap test of ry(0.6)|0> and ry(1.4)|0>: P(0) = (1 + |<a|b>|^2) / 2
qreg anc[1];
qreg a[1];
qreg b[1];
creg r[1];
ry(0.6) a[0];
ry(1.4) b[0];
h anc[0];
cswap anc[0], a[0], b[0];
h anc[0];
measure anc[0] -> r[0];
