"""Constant-thickness (fixed-width) pennation: l^M sin(alpha) = l_o^M sin(alpha_o).

As OpenSim's ``MuscleFixedWidthPennationModel``: the fibre may not shorten below the length at
which pennation reaches ``maximum_pennation_angle`` (or 1% of l_o^M if that angle is 0).
Lengths in m, angles in rad; arrays broadcast per muscle.
"""

from __future__ import annotations

import math

import numpy as np

from .. import mathops as mo


def minimum_fiber_length(optimal_fiber_length, pennation_at_optimal, maximum_pennation):
    """Shortest admissible fibre length (m)."""
    width = np.asarray(optimal_fiber_length) * np.sin(pennation_at_optimal)
    sin_max = np.sin(maximum_pennation)
    return np.where(np.asarray(maximum_pennation) > 1e-12, width / np.where(sin_max > 0, sin_max, 1),
                    0.01 * np.asarray(optimal_fiber_length))


def pennation_angle(fiber_length, width, maximum_pennation=math.acos(0.1)):
    """alpha = asin(w / l^M), capped at the maximum pennation angle."""
    ratio = width / fiber_length
    return mo.where(ratio < np.sin(maximum_pennation), mo.arcsin(mo.fmin(ratio, 1.0)),
                    maximum_pennation + 0.0 * ratio)


def fiber_length_along_tendon(fiber_length, width):
    """l^M cos(alpha) = sqrt(l^M² - w²) (m)."""
    return mo.sqrt(mo.fmax(fiber_length**2 - width**2, 0.0))


def fiber_length_from_projection(projected_length, width):
    """Fibre length whose projection on the tendon line is ``projected_length`` (m)."""
    return mo.sqrt(width**2 + mo.fmax(projected_length, 0.0) ** 2)
