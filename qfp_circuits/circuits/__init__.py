"""The circuits of amplitude estimation, one builder each: the oracle A, the Grover operator Q, the powers
Q^k A and canonical QPE; AmplitudeCircuits runs them with their oracle queries counted."""
