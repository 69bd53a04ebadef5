OPENQASM 2.0;
include "qelib1.inc";
// Deutsch-Jozsa with a balanced oracle f(x) = x0 xor x2 on four input qubits
gate oracle a, b, c, d, anc { cx a, anc; cx c, anc; }
qreg inp[4];
qreg anc[1];
creg r[4];
x anc[0];
h inp;
h anc[0];
oracle inp[0], inp[1], inp[2], inp[3], anc[0];
h inp;
measure inp -> r;
