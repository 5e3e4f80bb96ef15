"""The harvester mapping: a harvester's own fields -> what the strut sees (paper Eqs. 13-18).

A harvester of any kind acts on its strut as a force constant Bl [N/A] (strut force per
ampere = EMF per strut velocity), an inertance b [kg] (rotating parts seen at the strut) and,
driving its load R [ohm] through its coil resistance r [ohm], as the damper
C = Bl^2 / (R + r) [N s/m] of which the load collects the share R / (R + r) (Eqs. 17, 18).

This module is the one place where those relations are written. It uses plain arithmetic
only, so the same call maps plain floats (``Harvester``), NumPy arrays over designs
(``model.batch.DesignBatch``, sweeps) and CasADi symbols (the optimiser) alike.

Kinds (one :class:`HarvesterKind` each in :data:`KINDS`): "linear", a moving coil with flux
length B l [T m = N/A]; "rotary", a ball screw or rack and pinion of transmission ratio n
[rad of rotor per m of strut travel] driving a generator of torque constant k_tau [N m/A]
with rotor inertia J [kg m^2]: Bl = k_tau n, b = J n^2. A new kind is one more
``HarvesterKind`` here (its defining fields must also be optional fields of
``vehicle.Harvester`` and of the vehicle file's ``[unit.harvester]`` table).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

__all__ = [
    "KINDS",
    "HarvesterKind",
    "StrutElements",
    "damping",
    "kind_of",
    "load_share",
    "strut_elements",
]

Fields = Mapping[str, Any]
"""Harvester field name -> value (float, NumPy array or CasADi symbol), SI units."""


@dataclass(frozen=True)
class HarvesterKind:
    """One form of harvester: the fields that define it and its mapping to the strut.

    Parameters
    ----------
    name : str
        The kind's name ("linear", "rotary").
    keys : tuple of str
        Fields that define this form; a harvester of this kind gives all of them.
    force_key : str
        The field the force constant is proportional to (scaled to scale the damping while
        keeping the load share: ``Harvester.with_force_scale``, swept harvester damping).
    force_constant : callable
        fields -> Bl [N/A].
    inertance : callable
        fields -> b [kg] at the strut.
    """

    name: str
    keys: tuple[str, ...]
    force_key: str
    force_constant: Callable[[Fields], Any]
    inertance: Callable[[Fields], Any]


def _rotary_inertance(f: Fields):
    n = f["transmission_ratio"]
    return f["rotor_inertia"] * n * n


KINDS: dict[str, HarvesterKind] = {
    kind.name: kind
    for kind in (
        HarvesterKind(
            "linear",
            ("flux_length",),
            "flux_length",
            force_constant=lambda f: f["flux_length"],
            inertance=lambda f: 0.0,
        ),
        HarvesterKind(
            "rotary",
            ("torque_constant", "transmission_ratio", "rotor_inertia"),
            "torque_constant",
            force_constant=lambda f: f["torque_constant"] * f["transmission_ratio"],
            inertance=_rotary_inertance,
        ),
    )
}
"""Every harvester kind by name."""


@dataclass(frozen=True)
class StrutElements:
    """What a harvester is at its strut (floats, arrays or CasADi symbols, as given).

    Attributes
    ----------
    force_constant : Bl [N/A].
    damping : C = Bl^2 / (R + r) [N s/m] (Eq. 17).
    inertance : b [kg] (0 for a linear harvester).
    load_share : R / (R + r), the share of the harvester's dissipation the load collects
        (Eq. 18).
    """

    force_constant: Any
    damping: Any
    inertance: Any
    load_share: Any


def _given(value) -> bool:
    # Identity, not equality: a force constant of 0.0 (damping scaled to 0) is given.
    return value is not None and value is not False


def kind_of(fields: Fields) -> HarvesterKind:
    """The most specific kind whose defining fields are all given in ``fields``.

    A field counts as given unless it is None or False, so a kind may refine another by one
    more key (a flag such as a motion rectifier's on a rotary harvester): the kind with the
    most keys among those given wins.

    Parameters
    ----------
    fields : mapping
        Harvester field name -> value, None where not given.

    Returns
    -------
    HarvesterKind

    Raises
    ------
    ValueError
        If the fields give no kind completely, or two equally specific ones.
    """
    given = [k for k in KINDS.values() if all(_given(fields.get(key)) for key in k.keys)]
    most = max((len(k.keys) for k in given), default=0)
    best = [k for k in given if len(k.keys) == most]
    if len(best) != 1:
        raise ValueError(f"harvester fields give {len(best)} kinds, expected one: {fields}")
    return best[0]


def strut_elements(kind: HarvesterKind | str, fields: Fields) -> StrutElements:
    """Map a harvester's fields to its force constant, damping, inertance and load share.

    Parameters
    ----------
    kind : HarvesterKind or str
        The harvester's kind (or its name, a key of :data:`KINDS`).
    fields : mapping
        The kind's ``keys`` plus coil_resistance r [ohm] and load_resistance R [ohm]; floats,
        NumPy arrays (broadcast together) or CasADi symbols.

    Returns
    -------
    StrutElements
        Bl [N/A], C [N s/m], b [kg], R / (R + r).
    """
    kind = KINDS[kind] if isinstance(kind, str) else kind
    force = kind.force_constant(fields)
    R, r = fields["load_resistance"], fields["coil_resistance"]
    return StrutElements(
        force_constant=force,
        damping=damping(force, R, r),
        inertance=kind.inertance(fields),
        load_share=load_share(R, r),
    )


def damping(force_constant, load_resistance, coil_resistance):
    """Equivalent strut damping C = Bl^2 / (R + r) [N s/m] (Eq. 17).

    Parameters
    ----------
    force_constant : float, array or CasADi symbol
        Bl [N/A].
    load_resistance, coil_resistance : float, array or CasADi symbol
        R and r [ohm].

    Returns
    -------
    C [N s/m], of the inputs' type.
    """
    # Bl * Bl, not Bl**2: a float power raises OverflowError where a product gives inf.
    return force_constant * force_constant / (load_resistance + coil_resistance)


def load_share(load_resistance, coil_resistance):
    """Share R / (R + r) of the harvester's dissipation collected in the load (Eq. 18).

    Parameters
    ----------
    load_resistance, coil_resistance : float, array or CasADi symbol
        R and r [ohm].

    Returns
    -------
    R / (R + r), of the inputs' type.
    """
    return load_resistance / (load_resistance + coil_resistance)
