OPENQASM 2.0;
include "qelib1.inc";
// a VQE measurement circuit: ansatz with u3 and cx, then a basis change to measure X on q[0], Y on q[1]
qreg q[3];
creg zbasis[1];
creg xy[2];
u3(0.3, 0.2, -0.4) q[0];
u3(1.2, -0.5, 0.7) q[1];
u3(2.1, 0.9, 0.1) q[2];
cx q[0], q[1];
cx q[1], q[2];
u2(0.4, -1.1) q[2];
h q[0];
sdg q[1];
h q[1];
measure q[0] -> xy[0];
measure q[1] -> xy[1];
measure q[2] -> zbasis[0];
