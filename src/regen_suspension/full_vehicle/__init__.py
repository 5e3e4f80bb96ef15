"""The full (nonlinear) vehicle: static equilibrium under gravity, the nonlinear model
(tire lift-off, stops, rectifier) and the validity of the linear model."""
