OPENQASM 2.0;
include "qelib1.inc";
// three-qubit bit-flip code: encode, flip the middle qubit, measure the syndrome, correct, decode
qreg d[3];
qreg a[2];
creg syn[2];
creg out[1];
ry(0.9) d[0];
cx d[0], d[1];
cx d[0], d[2];
x d[1];                // the error
cx d[0], a[0];
cx d[1], a[0];
cx d[1], a[1];
cx d[2], a[1];
measure a -> syn;
if(syn==1) x d[0];
if(syn==3) x d[1];
if(syn==2) x d[2];
cx d[0], d[2];
cx d[0], d[1];
measure d[0] -> out[0];
