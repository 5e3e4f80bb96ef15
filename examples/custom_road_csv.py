"""A road of your own: a sampled profile from a CSV file (distance_m,height_m) on the left
wheels, an even road on the right, at 15 m/s; prints the energy ledger per unit.

Run: python examples/custom_road_csv.py [PROFILE.csv]
"""

import sys
from pathlib import Path

from regen_suspension.model import VehicleModel
from regen_suspension.roads import profiles as roads
from regen_suspension.time_domain.runs import run_road
from regen_suspension.vehicle import paper_vehicle

path = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent / "data" / "pothole.csv"
profile = roads.SampledProfile.from_csv(path)  # even road outside the sampled span
vehicle = paper_vehicle()
x = [u.x for u in vehicle.units]
y = [u.y for u in vehicle.units]
road = roads.pattern_road_input(x, y, 15.0, profile, which="left")
run = run_road(VehicleModel(vehicle), road, duration=1.0, method="exact")
led = run.ledger
print(f"profile {path.name}: {profile.distance.size} samples over {profile.period:.2f} m")
print("unit  input (J)  harvested (J)")
for i, (e_in, e_h) in enumerate(
    zip(led.input_energy_j, led.harvested_energy_j, strict=True), start=1
):
    print(f"{i:4d}  {e_in:9.3f}  {e_h:13.3f}")
print(f"residual {led.residual_j:.2e} J (relative {led.relative_residual:.1e})")
print(f"peak body acceleration {run.peak_body_acceleration:.3f} m/s^2")
