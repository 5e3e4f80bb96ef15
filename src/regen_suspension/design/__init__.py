"""Design: load-resistance choice, design-space sweeps and gradient-based optimisation."""
