"""The physics: the discretised Fokker-Planck problem, potential expressions, the FP PDE solver, the paper's
Algorithm 1 and the distances between grid densities."""
