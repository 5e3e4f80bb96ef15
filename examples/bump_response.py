"""The paper's half-sine bump (0.2 m, units 1 and 3) at three speeds: who collects the energy?

Run: python examples/bump_response.py
"""

from regen_suspension.model import VehicleModel
from regen_suspension.time_domain.runs import build_road, run_road
from regen_suspension.vehicle import paper_vehicle

vehicle = paper_vehicle()
model = VehicleModel(vehicle)
print("V (m/s)  harvested per unit (J)                  total (J)  peak body acc. (m/s^2)")
for speed in (30.0, 50.0, 70.0):
    road = build_road(vehicle, "ramp", speed, duration=1.5, height=0.2, units=[1, 3])
    run = run_road(model, road, duration=1.5)  # Newmark, dt = 0.0005 s, as the paper
    ledger = run.ledger
    per_unit = "  ".join(f"{e:8.1f}" for e in ledger.harvested_energy_j)
    print(
        f"{speed:7.0f}  {per_unit}  {ledger.total_harvested_j:9.1f}  "
        f"{run.peak_body_acceleration:8.2f}   (ledger residual {ledger.residual_j:.1e} J)"
    )
