"""Roll moment of inertia of the rotating part of the model, from its geometry and materials.

Derivation (paper, "Experimental Model and Measurements"): each wing is a flat plate of thickness
t = 0.317 cm, chord c = 10.16 cm, span l = 10.16 cm, from r_f = 1.27 cm to r_f + l; its
leading-edge surface (chord 1.73 cm) is brass, the rest aluminium. A strip of the plate of mass m
spread uniformly from r_f to r_f + l has I = m (r_f^2 + r_f l + l^2/3) about the roll axis (the
plate's thickness adds m t^2/12, negligible). The rotating front fuselage is modelled as a solid
aluminium cylinder of radius r_f and the given length, I = m r_f^2/2. Densities: aluminium
2700 kg/m^3, brass 8500 kg/m^3. With the default front-body length of 0.15 m this gives about
1.2e-3 kg m^2, nearly all of it from the two wings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

ALUMINIUM = 2700.0  # kg/m^3
BRASS = 8500.0  # kg/m^3


@dataclass(frozen=True)
class InertiaModel:
    """Inputs of the roll-inertia estimate (SI)."""

    chord: float
    span: float
    fuselage_radius: float
    thickness: float = 0.00317
    le_chord: float = 0.0173
    le_density: float = BRASS
    plate_density: float = ALUMINIUM
    front_body_length: float = 0.15
    front_body_density: float = ALUMINIUM

    def wing_mass(self) -> float:
        """Mass of one wing with its surfaces, kg."""
        area_le = self.le_chord * self.span
        area_rest = (self.chord - self.le_chord) * self.span
        return self.thickness * (area_le * self.le_density + area_rest * self.plate_density)

    def roll_inertia(self) -> float:
        """Moment of inertia of both wings and the front body about the roll axis, kg m^2."""
        rf, ll = self.fuselage_radius, self.span
        wings = 2.0 * self.wing_mass() * (rf**2 + rf * ll + ll**2 / 3.0 + self.thickness**2 / 12.0)
        body_mass = self.front_body_density * math.pi * rf**2 * self.front_body_length
        return wings + 0.5 * body_mass * rf**2
