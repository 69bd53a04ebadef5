OPENQASM 2.0;
include "qelib1.inc";
// phase estimation of T (phase 1/8) with 3 counting qubits: the register reads 001 (= 1/8 * 8)
gate iqft3 a, b, c { swap a, c; h a; cu1(-pi/2) a, b; h b; cu1(-pi/4) a, c; cu1(-pi/2) b, c; h c; }
qreg cnt[3];
qreg psi[1];
creg phase[3];
x psi[0];
h cnt;
cu1(pi/4) cnt[0], psi[0];
cu1(pi/4) cnt[1], psi[0];
cu1(pi/4) cnt[1], psi[0];
cu1(pi/4) cnt[2], psi[0];
cu1(pi/4) cnt[2], psi[0];
cu1(pi/4) cnt[2], psi[0];
cu1(pi/4) cnt[2], psi[0];
iqft3 cnt[0], cnt[1], cnt[2];
measure cnt -> phase;
