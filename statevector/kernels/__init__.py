"""The state-vector kernels by concern; :mod:`statevector.apply` is their public entry point."""
