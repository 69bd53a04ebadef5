OPENQASM 2.0;
include "qelib1.inc";
// iterative phase estimation of u1(2*pi*5/8) with one reused ancilla and feed-forward corrections
qreg anc[1];
qreg psi[1];
creg b0[1];
creg b1[1];
creg b2[1];
x psi[0];
// bit 2 (least significant of the phase): U^4
h anc[0];
cu1(4*2*pi*5/8) anc[0], psi[0];
h anc[0];
measure anc[0] -> b2[0];
reset anc[0];
// bit 1: U^2, corrected by bit 2
h anc[0];
cu1(2*2*pi*5/8) anc[0], psi[0];
if(b2==1) u1(-pi/2) anc[0];
h anc[0];
measure anc[0] -> b1[0];
reset anc[0];
// bit 0: U, corrected by bits 1 and 2
h anc[0];
cu1(2*pi*5/8) anc[0], psi[0];
if(b1==1) u1(-pi/2) anc[0];
if(b2==1) u1(-pi/4) anc[0];
h anc[0];
measure anc[0] -> b0[0];
