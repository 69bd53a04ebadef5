// a header comment before the version line
OPENQASM 2.0; // trailing comment
qreg q[2];    // a register before the include
include "qelib1.inc";   // include after a declaration, as the grammar allows
creg c[2];
gate   mygate ( theta )   a ,b   // a comment inside a declaration
{
  // a comment inside a body
  rx( theta ) a ;
  cx a , b ; // and after a statement
}
mygate(pi /
       3) q[0],
      q[1];
measure q[0]   ->   c[0];
measure q[1]->c[1];
