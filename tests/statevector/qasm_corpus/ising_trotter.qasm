OPENQASM 2.0;
include "qelib1.inc";
// transverse-field Ising chain, three first-order Trotter steps with rzz and rx
gate step(j, h) a, b, c { rzz(j) a, b; rzz(j) b, c; rx(h) a; rx(h) b; rx(h) c; }
qreg spin[3];
creg m[3];
step(0.2, 0.5) spin[0], spin[1], spin[2];
step(0.2, 0.5) spin[0], spin[1], spin[2];
step(0.2, 0.5) spin[0], spin[1], spin[2];
measure spin -> m;
