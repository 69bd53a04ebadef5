OPENQASM 2.0;
include "qelib1.inc";
// half adder on superposed inputs: sum = a xor b, carry = a and b
qreg in[2];
qreg sum[1];
qreg carry[1];
creg sbit[1];
creg cr[1];
creg inputs[2];
h in;
cx in[0], sum[0];
cx in[1], sum[0];
ccx in[0], in[1], carry[0];
measure in -> inputs;
measure sum[0] -> sbit[0];
measure carry[0] -> cr[0];
