OPENQASM 2.0;
include "qelib1.inc";
// phase kickback: a controlled-phase on an eigenstate writes the phase onto the control
qreg ctrl[2];
qreg eig[1];
creg m[2];
x eig[0];
h ctrl;
cu1(pi) ctrl[0], eig[0];
cu1(pi/2) ctrl[1], eig[0];
cu1(pi/2) ctrl[1], eig[0];
h ctrl;
measure ctrl -> m;
