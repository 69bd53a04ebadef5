OPENQASM 2.0;
include "qelib1.inc";
// entanglement swapping: Bell pairs (0,1) and (2,3), a Bell measurement of (1,2) entangles 0 and 3
qreg q[4];
creg bm[2];
creg ends[2];
h q[0]; cx q[0], q[1];
h q[2]; cx q[2], q[3];
cx q[1], q[2];
h q[1];
measure q[1] -> bm[0];
measure q[2] -> bm[1];
if(bm==2) x q[3];
if(bm==3) x q[3];
if(bm==1) z q[3];
if(bm==3) z q[3];
cx q[0], q[3];  // undo the Bell pair (0, 3): the ends then read 00 in every shot
h q[0];
measure q[0] -> ends[0];
measure q[3] -> ends[1];
