"""Mean harvested power of a sinusoidal road on the right wheels, for the four damping cases
of the paper: where is the peak, and how much of the road's input is collected?

Run: python examples/harvest_spectrum.py
"""

import numpy as np

from regen_suspension.linear.spectra import compute_spectra, frequency_grid
from regen_suspension.model import VehicleModel
from regen_suspension.vehicle import paper_vehicle

vehicle = paper_vehicle()
omega = frequency_grid(VehicleModel(vehicle), omega_max=100.0)  # rad/s; = V for beta = 1 rad/m
print("damping  peak harvested (W, H = 0.05 m)  at omega (rad/s)  collection ratio there")
for scale in (0.25, 0.5, 0.75, 1.0):
    s = compute_spectra(vehicle, omega, "right", damping_scale=scale, height=0.05)
    i = int(np.argmax(s.harvested_power_total))
    print(
        f"{100 * scale:5.0f} %  {s.harvested_power_total[i]:30.0f}  {omega[i]:16.2f}  "
        f"{s.powers.collection_ratio[i]:22.4f}"
    )
