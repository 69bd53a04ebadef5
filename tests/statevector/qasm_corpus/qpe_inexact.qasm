OPENQASM 2.0;
include "qelib1.inc";
// phase estimation of u1(2*pi/3): the phase 1/3 is not a 3-bit fraction, so the counts spread
qreg a[3];
qreg tgt[1];
creg m[3];
x tgt[0];
h a;
cu1(2*pi/3) a[0], tgt[0];
cu1(4*pi/3) a[1], tgt[0];
cu1(8*pi/3) a[2], tgt[0];
// inverse QFT
swap a[0], a[2];
h a[0];
cu1(-pi/2) a[0], a[1];
h a[1];
cu1(-pi/4) a[0], a[2];
cu1(-pi/2) a[1], a[2];
h a[2];
measure a -> m;
