"""Ride control: LQR-optimal active suspension and regenerative semi-active control."""
