OPENQASM 2.0;
include "qelib1.inc";
// conditions on a two-bit register value: each of the four outcomes triggers its own gate
qreg q[3];
creg r[2];
creg out[1];
h q[0];
h q[1];
measure q[0] -> r[0];
measure q[1] -> r[1];
if(r==0) ry(0.3) q[2];
if(r==1) ry(1.1) q[2];
if(r==2) ry(2.0) q[2];
if(r==3) x q[2];
measure q[2] -> out[0];
