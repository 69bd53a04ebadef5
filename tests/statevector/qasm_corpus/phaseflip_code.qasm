OPENQASM 2.0;
include "qelib1.inc";
// three-qubit phase-flip code with a Z error on q[2], syndrome through ancillas and reset
qreg q[3];
qreg anc[2];
creg syn[2];
creg res[1];
ry(2.0) q[0];
cx q[0], q[1];
cx q[0], q[2];
h q;
z q[2];               // the error
h q;
cx q[0], anc[0];
cx q[1], anc[0];
cx q[1], anc[1];
cx q[2], anc[1];
measure anc -> syn;
if(syn==2) x q[2];
if(syn==1) x q[0];
if(syn==3) x q[1];
reset anc;
cx q[0], q[2];
cx q[0], q[1];
measure q[0] -> res[0];
