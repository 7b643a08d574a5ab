"""The exact best move of one coordinate: the minimiser of f_obj along one joint or one base motion.

The incremental chain pass (robot/incremental.py) gives f_obj along one coordinate in closed form:
- a revolute joint moved to t: f^2 = A - 2 (B cos t + C sin t) = A - 2 R cos(t - phi), with
  R = hypot(B, C) and phi = atan2(C, B): the minimum is at t = phi (mod 2 pi);
- a prismatic joint moved to t (mm): f^2 = A + t (2 B + t): the minimum is at t = -B;
- the base moved by s along its heading h: f^2 = ||e + s h||^2 (e = effector - target): s = -e.h;
- the base turned by a in place: the effector's horizontal offset r from the base (and the target's,
  d) give f^2 = |r|^2 + |d|^2 - 2 (r.d cos a + (r x d) sin a) + dz^2: a = atan2(r x d, r.d);
- the base turned by a, then driven by s along its new heading (`base_drive`): the effector's
  horizontal position meets the target's when the target's lateral offset in the turned base frame
  equals the effector's, p_y: a = alpha - asin(p_y / rho) - theta (forwards) or its mirror
  alpha + asin(p_y / rho) - pi - theta (backwards), with rho, alpha the target's distance and
  bearing from the base axis, and then s = the projection, as for a translation.
Every minimiser is taken over an interval (the joint limits and the largest move per round): the
function is unimodal on any interval shorter than a turn, so the minimum over it is the free
minimiser if the interval holds it, else the better end. Where no closed form exists (the pose
objective), a golden-section search over the same interval (`golden_minimiser`). Lengths in mm,
angles in rad. Pure functions.
"""

from __future__ import annotations

import math
from collections.abc import Callable

TWO_PI = 2.0 * math.pi
GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
GOLDEN_TOLERANCE = 1e-9  # rad or mm: where the golden-section search stops


def _clamped(value: float, low: float, high: float) -> float:
    return min(max(value, low), high)


def revolute_minimiser(b: float, c: float, angle_rad: float, low_rad: float, high_rad: float) -> float:
    """The joint value in [low_rad, high_rad] (an interval around `angle_rad`, shorter than a turn)
    that minimises A - 2 (B cos t + C sin t)."""
    phi = math.atan2(c, b)
    nearest = phi + TWO_PI * round((angle_rad - phi) / TWO_PI)  # the image of phi nearest the current angle
    for candidate in (nearest, nearest - TWO_PI, nearest + TWO_PI):
        if low_rad <= candidate <= high_rad:
            return candidate
    # phi is outside: the better end (the larger B cos t + C sin t).
    return max((low_rad, high_rad), key=lambda t: b * math.cos(t) + c * math.sin(t))


def prismatic_minimiser(b: float, low_mm: float, high_mm: float) -> float:
    """The value in [low_mm, high_mm] that minimises A + t (2 B + t)."""
    return _clamped(-b, low_mm, high_mm)


def base_translation_mm(error_mm: tuple[float, float, float], theta_rad: float, max_mm: float) -> float:
    """The signed translation along the heading, within +-max_mm, that minimises ||e + s h||
    (error_mm = effector - target, world frame)."""
    return _clamped(-(error_mm[0] * math.cos(theta_rad) + error_mm[1] * math.sin(theta_rad)), -max_mm, max_mm)


def base_turn_rad(offset_mm: tuple[float, float], target_offset_mm: tuple[float, float], max_rad: float) -> float:
    """The signed turn in place, within +-max_rad, that brings the effector's horizontal offset from the
    base axis (`offset_mm`) nearest the target's (`target_offset_mm`), both in the world frame."""
    rx, ry = offset_mm
    dx, dy = target_offset_mm
    return _clamped(math.atan2(rx * dy - ry * dx, rx * dx + ry * dy), -max_rad, max_rad)


def base_drive(base_mm_rad: tuple[float, float, float], effector_base_mm: tuple[float, float],
               target_mm: tuple[float, float], max_mm: float, max_rad: float) -> tuple[tuple[float, float], ...]:
    """The turns in place then drives along the new heading, (turn_rad, drive_mm) each within +-max_rad
    and +-max_mm, that bring the effector's horizontal position onto the target's: forwards and
    backwards (see the module docstring). `base_mm_rad` = (x_mm, y_mm, theta_rad) in the world frame,
    `effector_base_mm` = the effector's (x, y) in the base frame, `target_mm` = the target's (x, y),
    world frame. Where the target is nearer the base axis than the effector's lateral offset, the
    turn that brings it nearest."""
    x, y, theta = base_mm_rad
    px, py = effector_base_mm
    rx, ry = target_mm[0] - x, target_mm[1] - y
    rho = math.hypot(rx, ry)
    alpha = math.atan2(ry, rx)
    lateral = math.asin(_clamped(py / rho, -1.0, 1.0)) if rho > 0.0 else 0.0
    drives = []
    for heading in (alpha - lateral, alpha + lateral - math.pi):
        turn = _clamped(math.remainder(heading - theta, TWO_PI), -max_rad, max_rad)
        phi = theta + turn
        drives.append((turn, _clamped(rx * math.cos(phi) + ry * math.sin(phi) - px, -max_mm, max_mm)))
    return tuple(drives)


def golden_minimiser(f: Callable[[float], float], low: float, high: float,
                     tolerance: float = GOLDEN_TOLERANCE) -> float:
    """A minimiser of `f` on [low, high] by golden-section search (exact for a unimodal `f`); the
    ends are candidates too."""
    a, b = low, high
    x1, x2 = b - GOLDEN * (b - a), a + GOLDEN * (b - a)
    f1, f2 = f(x1), f(x2)
    while b - a > tolerance:
        if f1 < f2:
            b, x2, f2 = x2, x1, f1
            x1 = b - GOLDEN * (b - a)
            f1 = f(x1)
        else:
            a, x1, f1 = x1, x2, f2
            x2 = a + GOLDEN * (b - a)
            f2 = f(x2)
    inner = x1 if f1 < f2 else x2
    return min((inner, low, high), key=f)
