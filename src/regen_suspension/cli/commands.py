"""The commands of the CLI, in help order, with their one-line summaries.

Kept apart from the command modules so that ``regen-suspension --help`` and ``--version`` can
list every command without importing any of them (and with them CasADi, python-control and
SciPy); a command's own module is imported only when that command is run or asked for help.
"""

SUMMARIES = {
    "derive": "derive the equations symbolically and write the generated CasADi code",
    "matrices": "print M, C, K, K_road, C_road (SI units)",
    "static": "static equilibrium under gravity: tire loads, spring compressions, deflections",
    "modes": "natural frequencies, symmetry and mode shapes",
    "harmonic": "steady-state mean powers per unit on a sinusoidal road",
    "random-road": "harvested power, comfort, travel and tire load on an ISO 8608 random road",
    "road-spectrum": (
        "displacement PSD, fitted ISO 8608 roughness and waviness, class of road tracks"
    ),
    "bode": "Bode plots (python-control) of road-to-output responses, damping cases overlaid",
    "lqr": "LQR active suspension vs the harvesting suspension on a random road",
    "semi-active": "regenerative semi-active control (skyhook, clipped LQR) vs passive and active",
    "simulate": (
        "time history on a bump, sinusoid, ISO 8608 road or OpenCRG surface, with the energy ledger"
    ),
    "drive": "drive a speed profile (UDDS, HWFET or a CSV) over a road in space: energy per km",
    "paper": "reproduce the paper: Table 1, Figs. 2-15, energy ledgers, claims -> report",
    "sweep": "evaluate a design-space sweep (TOML spec) into a Parquet dataset, resumably",
    "optimize": "optimal design on an ISO 8608 random road (IPOPT, exact gradients)",
    "export-c": "write the model functions as C source + header (CasADi code generator)",
    "export-fmu": "write the vehicle as an FMI 3.0 Model Exchange FMU (needs gcc)",
    "bench": "benchmarks against the tools users would otherwise use (from a checkout)",
}
