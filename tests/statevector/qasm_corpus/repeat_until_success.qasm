OPENQASM 2.0;
include "qelib1.inc";
// two rounds of a repeat-until-success step: the ancilla heralds, failures are undone by if
qreg anc[1];
qreg tgt[1];
creg flag[1];
creg out[1];
h anc[0];
ch anc[0], tgt[0];
measure anc[0] -> flag[0];
if(flag==1) h tgt[0];
reset anc[0];
h anc[0];
cx anc[0], tgt[0];
measure anc[0] -> flag[0];
if(flag==0) x tgt[0];
measure tgt[0] -> out[0];
