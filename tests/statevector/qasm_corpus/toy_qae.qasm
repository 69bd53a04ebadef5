OPENQASM 2.0;
include "qelib1.inc";
// canonical amplitude estimation of a = sin^2(0.3) with 3 evaluation qubits
// A = ry(0.6) on the objective qubit; Q = A S0 A^dg S_chi is ry(1.2) on it (up to a phase)
gate cq(t) c, obj { cry(2*t) c, obj; }
qreg eval[3];
qreg obj[1];
creg est[3];
ry(0.6) obj[0];
h eval;
cq(0.6) eval[0], obj[0];
cq(1.2) eval[1], obj[0];
cq(2.4) eval[2], obj[0];
swap eval[0], eval[2];
h eval[0];
cu1(-pi/2) eval[0], eval[1];
h eval[1];
cu1(-pi/4) eval[0], eval[2];
cu1(-pi/2) eval[1], eval[2];
h eval[2];
measure eval -> est;
