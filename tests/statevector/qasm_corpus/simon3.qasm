OPENQASM 2.0;
include "qelib1.inc";
// Simon's problem with secret s = 110: the first register reads y with y.s = 0
qreg inp[3];
qreg f[3];
creg yout[3];
h inp;
cx inp[0], f[0];
cx inp[1], f[1];
cx inp[2], f[2];
cx inp[1], f[1];
cx inp[1], f[2];
barrier inp, f;
measure f[0] -> yout[0];
h inp;
measure inp -> yout;
