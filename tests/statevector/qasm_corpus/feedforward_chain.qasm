OPENQASM 2.0;
include "qelib1.inc";
// a chain of measurements whose outcomes steer later rotations
qreg q[3];
creg a[1];
creg b[1];
creg c[1];
ry(1.2) q[0];
measure q[0] -> a[0];
if(a==1) ry(0.5) q[1];
if(a==0) ry(2.5) q[1];
measure q[1] -> b[0];
if(b==1) h q[2];
if(b==1) t q[2];
if(b==1) h q[2];
measure q[2] -> c[0];
