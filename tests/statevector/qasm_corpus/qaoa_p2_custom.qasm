OPENQASM 2.0;
include "qelib1.inc";
// two QAOA layers on a triangle with the cost layer as a parameterised custom gate
gate zz(g) a, b { cx a, b; rz(g) b; cx a, b; }
gate cost(g) a, b, c { zz(g) a, b; zz(g) b, c; zz(g) a, c; }
gate mixer(b) a, b2, c { rx(2*b) a; rx(2*b) b2; rx(2*b) c; }
qreg q[3];
creg c[3];
h q;
cost(1.1) q[0], q[1], q[2];
mixer(0.35) q[0], q[1], q[2];
cost(0.6) q[0], q[1], q[2];
mixer(0.8) q[0], q[1], q[2];
measure q -> c;
