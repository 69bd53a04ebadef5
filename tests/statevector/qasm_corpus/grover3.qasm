OPENQASM 2.0;
include "qelib1.inc";
// Grover search over 3 qubits for |101>, two iterations, with a custom ccz
gate ccz a, b, c { h c; ccx a, b, c; h c; }
gate oracle101 a, b, c { x b; ccz a, b, c; x b; }
gate diffuse a, b, c { h a; h b; h c; x a; x b; x c; ccz a, b, c; x a; x b; x c; h a; h b; h c; }
qreg q[3];
creg c[3];
h q;
oracle101 q[0], q[1], q[2];
diffuse q[0], q[1], q[2];
oracle101 q[0], q[1], q[2];
diffuse q[0], q[1], q[2];
measure q -> c;
