"""Exports of the model: C source of the generated functions and FMI 3.0 FMUs."""
