"""Numerical kernels and standard filters that know nothing of vehicles: frequency-response
evaluation, time integrators, and the ISO 2631-1 comfort weightings."""
