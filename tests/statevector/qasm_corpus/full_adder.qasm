OPENQASM 2.0;
include "qelib1.inc";
// full adder over all eight inputs (a, b, cin) in superposition
gate fadd a, b, cin, cout { ccx a, b, cout; cx a, b; ccx b, cin, cout; cx b, cin; cx a, b; }
qreg abc[3];
qreg cout[1];
creg inp[3];
creg res[2];
h abc;
fadd abc[0], abc[1], abc[2], cout[0];
measure abc[0] -> inp[0];
measure abc[1] -> inp[1];
measure abc[2] -> res[0];    // cin now holds the sum bit
measure cout[0] -> res[1];
