"""Suspension controllers: the force the linkage-generator is to make each exchange step, and how.

A controller maps the plant state at the start of a step, and the supercapacitor
voltage the bus reported after the previous one, to a :class:`Command`: the force on
the suspension (positive pushes the body up and the wheel down) and the drive mode
the inverter may use to make it (a ``model.linkage_generator.Drive``). The force is made by
the machine through the linkage, so the physics decides how much of it arrives.

Modes (``active_controller.mode``):

``passive``
    The conventional viscous damper is part of the plant; there is no actuator.
``regen``
    The linkage and generator replace the damper and harvest through the diode
    bridge; no command.
``semi_skyhook``, ``semi_groundhook``
    Semi-active by load modulation: the law's force where it brakes the suspension
    (``F v_rel < 0``), none where it would push; the inverter only regenerates, so the
    mode never draws energy.
``active_skyhook``, ``active_lqr``
    Fully active: the law's force either way, the machine motoring from the
    supercapacitor where it must (needs a locked clutch).
``energy_aware``
    The law of ``energy_aware_law`` fully active while the supercapacitor holds
    energy (above ``spend_above_voltage_v`` until it falls to
    ``harvest_below_voltage_v``), semi-active and harvesting otherwise.

Laws: skyhook ``F = -c_sky x_b' - c_p (x_b' - x_w')``, groundhook
``F = c_gnd x_w' - c_p (x_b' - x_w')``, and LQR ``F = -K [x_b', x_w', x_b - x_w, x_w - x_g]``
designed on the plant model (:func:`lqr_gains`). Every force is held to
``force_limit_n``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from suspension_regen.model.arrays import FloatArray
from suspension_regen.model.compiled import kernel
from suspension_regen.model.kinds import (
    DRIVES,
    ENERGY_AWARE_LAWS,
    MODE_LAWS,
    MODES,
    ControlLaw,
    ControllerMode,
    Drive,
)
from suspension_regen.model.quarter_car import QuarterCarParameters, QuarterCarState


class Command(NamedTuple):
    """What the controller asks of the linkage-generator for one step."""

    force_n: float
    drive: str


@dataclass(frozen=True)
class ControllerSettings:
    """Mode, gains and limits of the controller."""

    mode: str
    skyhook_damping_n_s_per_m: float = 3000.0
    groundhook_damping_n_s_per_m: float = 1000.0
    passive_damping_n_s_per_m: float = 300.0
    lqr_body_accel_weight: float = 1.0
    lqr_travel_weight_per_s4: float = 1.0e3
    lqr_tire_weight_per_s4: float = 1.0e4
    lqr_force_weight_per_kg2: float = 1.0e-6
    force_limit_n: float = 2000.0
    energy_aware_law: str = ControlLaw.SKYHOOK
    spend_above_voltage_v: float = 20.0
    harvest_below_voltage_v: float = 12.0
    sample_rate_hz: float = 1000.0
    """Rate at which a digital controller samples the plant and holds its command, its own clock:
    a whole number of exchange steps per sample, at least one; 0: every exchange step."""


@dataclass(frozen=True)
class LqrDesign:
    """State-feedback gains of ``F = -K x`` and the Riccati solution they come from."""

    gains: np.ndarray
    riccati: np.ndarray
    a: np.ndarray
    b: np.ndarray
    q: np.ndarray
    r: float
    n: np.ndarray


def design_matrices(params: QuarterCarParameters) -> tuple[np.ndarray, np.ndarray]:
    """``x' = A x + B F`` for ``x = [x_b', x_w', x_b - x_w, x_w - x_g]`` with the road's velocity as
    the disturbance.
    """
    mb, mw, ks, cs, kt = params.symbols()
    a = np.array(
        [
            [-cs / mb, cs / mb, -ks / mb, 0.0],
            [cs / mw, -cs / mw, ks / mw, -kt / mw],
            [1.0, -1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
        ]
    )
    b = np.array([[1.0 / mb], [-1.0 / mw], [0.0], [0.0]])
    return a, b


def lqr_gains(params: QuarterCarParameters, settings: ControllerSettings) -> LqrDesign:
    """LQR minimising ``E[w_a x_b''^2 + w_s (x_b - x_w)^2 + w_t (x_w - x_g)^2 + w_F F^2]``.

    The body acceleration depends on the force itself, so the cost has a cross term
    ``2 x' N F``; the gains are ``K = R^-1 (B' P + N')`` from the continuous Riccati solution ``P``.
    """
    a, b = design_matrices(params)
    body_accel_row = np.concatenate([a[0], b[0]])
    outputs = np.array(
        [
            np.sqrt(settings.lqr_body_accel_weight) * body_accel_row,
            np.sqrt(settings.lqr_travel_weight_per_s4) * np.array([0.0, 0.0, 1.0, 0.0, 0.0]),
            np.sqrt(settings.lqr_tire_weight_per_s4) * np.array([0.0, 0.0, 0.0, 1.0, 0.0]),
        ]
    )
    c, d = outputs[:, :4], outputs[:, 4:]
    q = c.T @ c
    n = c.T @ d
    r = float((d.T @ d)[0, 0] + settings.lqr_force_weight_per_kg2)
    from scipy.linalg import solve_continuous_are  # only the LQR modes pay its import

    riccati = solve_continuous_are(a, b, q, np.array([[r]]), s=n)
    gains = (b.T @ riccati + n.T) / r
    return LqrDesign(gains=gains[0], riccati=riccati, a=a, b=b, q=q, r=r, n=n)


MODE_CODES = {mode: float(index) for index, mode in enumerate(MODES)}
"""The number the compiled step knows each mode by (its place in ``MODES``)."""
LAW_CODES = {None: 0.0, ControlLaw.SKYHOOK: 1.0, ControlLaw.GROUNDHOOK: 2.0, ControlLaw.LQR: 3.0}
NO_LAW, SKYHOOK_LAW, GROUNDHOOK_LAW, LQR_LAW = 0.0, 1.0, 2.0, 3.0
ACTIVE_SKYHOOK_CODE = MODE_CODES[ControllerMode.ACTIVE_SKYHOOK]
ACTIVE_LQR_CODE = MODE_CODES[ControllerMode.ACTIVE_LQR]
ENERGY_AWARE_CODE = MODE_CODES[ControllerMode.ENERGY_AWARE]
UNCONTROLLED_CODES = (
    MODE_CODES[ControllerMode.PASSIVE],
    MODE_CODES[ControllerMode.REGEN],
)
OFF_CODE, REGENERATE_CODE, MOTOR_CODE = Drive.OFF.code, Drive.REGENERATE.code, Drive.MOTOR.code
(
    K_MODE,
    K_LAW,
    K_SKYHOOK,
    K_GROUNDHOOK,
    K_PASSIVE,
    K_FORCE_LIMIT,
    K_SPEND_ABOVE,
    K_HARVEST_BELOW,
    K_HOLD_STEPS,
    K_GAINS,
) = range(10)
"""Slots of the controller's parameter array; the four LQR gains from ``K_GAINS`` on."""
C_DECISION, C_HELD_STEPS, C_FORCE, C_DRIVE = range(4)
"""Slots of the controller's state: the energy-aware decision, the exchange steps the command has
been held, and the command held."""
UNDECIDED, HARVESTING, SPENDING = -1.0, 0.0, 1.0
"""The energy-aware mode's state: not yet decided, harvesting, spending."""


class Controller:
    """The controller of one mode; :meth:`step` once per exchange step, the compiled
    :func:`controller_step` on its arrays."""

    def __init__(
        self,
        settings: ControllerSettings,
        plant: QuarterCarParameters,
        exchange_period_s: float | None = None,
    ) -> None:
        if settings.mode not in MODES:
            raise ValueError(
                f"unknown controller mode {settings.mode!r}; allowed: {', '.join(MODES)}"
            )
        if settings.energy_aware_law not in ENERGY_AWARE_LAWS:
            raise ValueError(
                f"unknown energy-aware law {settings.energy_aware_law!r}; allowed:"
                f" {', '.join(ENERGY_AWARE_LAWS)}"
            )
        if settings.harvest_below_voltage_v > settings.spend_above_voltage_v:
            raise ValueError("harvest_below_voltage_v must not exceed spend_above_voltage_v")
        self.settings = settings
        law = law_of(settings)
        params = np.zeros(K_GAINS + 4)
        params[K_MODE] = MODE_CODES[ControllerMode(settings.mode)]
        params[K_LAW] = LAW_CODES[law]
        params[K_SKYHOOK] = settings.skyhook_damping_n_s_per_m
        params[K_GROUNDHOOK] = settings.groundhook_damping_n_s_per_m
        params[K_PASSIVE] = settings.passive_damping_n_s_per_m
        params[K_FORCE_LIMIT] = settings.force_limit_n
        params[K_SPEND_ABOVE] = settings.spend_above_voltage_v
        params[K_HARVEST_BELOW] = settings.harvest_below_voltage_v
        params[K_HOLD_STEPS] = (
            1 if exchange_period_s is None else hold_steps(settings, exchange_period_s)
        )
        if law == ControlLaw.LQR:
            params[K_GAINS:] = lqr_gains(plant, settings).gains
        self.kernel_params = params
        self.state = np.array([UNDECIDED, 0.0, 0.0, OFF_CODE])

    def law_force_n(self, plant: QuarterCarState) -> float:
        """The control law's force, before the mode's limits."""
        return float(law_force_n(self.kernel_params, *law_inputs(plant)))

    def law(self, plant: QuarterCarState) -> tuple[float, tuple[float, ...]]:
        """The law behind the command :meth:`step` just gave from ``plant``: its force before
        the limit and the gate, and its gradient (:func:`command_law`)."""
        gradient = np.zeros(4)
        force = command_law(self.state, self.kernel_params, *law_inputs(plant), gradient)
        return float(force), tuple(gradient.tolist())

    def step(self, plant: QuarterCarState, capacitor_voltage_v: float) -> Command:
        """The command for this step from the plant state and the supercapacitor voltage."""
        force, drive = controller_step(
            self.state, self.kernel_params, *law_inputs(plant), capacitor_voltage_v
        )
        return Command(force, DRIVES[int(drive)])


def law_inputs(plant: QuarterCarState) -> tuple[float, float, float, float]:
    """What every law reads of the plant's state: ``x_b'``, ``x_w'``, the suspension travel and
    the tyre deflection."""
    return (
        plant.body_velocity_mps,
        plant.wheel_velocity_mps,
        plant.suspension_travel_m,
        plant.tire_deflection_m,
    )


@kernel
def law_force_n(
    k: FloatArray,
    body_velocity_mps: float,
    wheel_velocity_mps: float,
    suspension_travel_m: float,
    tire_deflection_m: float,
) -> float:
    """The control law's force, held to the force limit (compiled)."""
    relative = body_velocity_mps - wheel_velocity_mps
    law = k[K_LAW]
    if law == SKYHOOK_LAW:
        force = -k[K_SKYHOOK] * body_velocity_mps - k[K_PASSIVE] * relative
    elif law == GROUNDHOOK_LAW:
        force = k[K_GROUNDHOOK] * wheel_velocity_mps - k[K_PASSIVE] * relative
    elif law == LQR_LAW:
        state = np.array(
            [body_velocity_mps, wheel_velocity_mps, suspension_travel_m, tire_deflection_m]
        )
        force = -np.dot(k[K_GAINS:], state)
    else:
        return 0.0
    limit = k[K_FORCE_LIMIT]
    return float(max(-limit, min(limit, force)))


@kernel
def controller_step(
    s: FloatArray,
    k: FloatArray,
    body_velocity_mps: float,
    wheel_velocity_mps: float,
    suspension_travel_m: float,
    tire_deflection_m: float,
    capacitor_voltage_v: float,
) -> tuple[float, float]:
    """The command for this step, as a force and a drive code (compiled; slots ``C_`` of ``s``).

    The controller samples once per ``K_HOLD_STEPS`` exchange steps and holds its command in
    between, so its law runs at its own rate whatever ``sim.rate_hz``."""
    if s[C_HELD_STEPS] > 0.0:
        s[C_HELD_STEPS] -= 1.0
        return s[C_FORCE], s[C_DRIVE]
    s[C_HELD_STEPS] = k[K_HOLD_STEPS] - 1.0
    mode = k[K_MODE]
    force, drive = 0.0, OFF_CODE
    if mode not in UNCONTROLLED_CODES:
        force = law_force_n(
            k, body_velocity_mps, wheel_velocity_mps, suspension_travel_m, tire_deflection_m
        )
        if mode in (ACTIVE_SKYHOOK_CODE, ACTIVE_LQR_CODE) or (
            mode == ENERGY_AWARE_CODE and _spends(s, k, capacitor_voltage_v)
        ):
            drive = MOTOR_CODE
        else:
            relative = body_velocity_mps - wheel_velocity_mps
            force, drive = (force if force * relative < 0.0 else 0.0), REGENERATE_CODE
    s[C_FORCE], s[C_DRIVE] = force, drive
    return force, drive


@kernel
def command_law(
    s: FloatArray,
    k: FloatArray,
    body_velocity_mps: float,
    wheel_velocity_mps: float,
    suspension_travel_m: float,
    tire_deflection_m: float,
    gradient: FloatArray,
) -> float:
    """The law behind the command :func:`controller_step` just gave from this state: returns the
    law's force before the force limit and the semi-active gate, and writes its gradient
    ``d force / d [x_b', x_w', x_b - x_w, x_w - x_g]`` (N s/m, N/m) into ``gradient``. Where
    the controller holds the command of an earlier sample, or its mode has no law, it returns
    that command with a zero gradient.

    The pipelined exchange sends both beside the command, so that the linkage-generator, which
    applies the command a period after the controller computed it, applies the law at the state
    it steps from (:func:`corrected_command`): the law's linear part carried over the
    one-sample delay, its limit and gate taken where it is applied."""
    gradient[:] = 0.0
    sampled = s[C_HELD_STEPS] == k[K_HOLD_STEPS] - 1.0
    law = k[K_LAW]
    if not sampled or k[K_MODE] in UNCONTROLLED_CODES or law == NO_LAW:
        return float(s[C_FORCE])
    if law == SKYHOOK_LAW:
        gradient[0] = -k[K_SKYHOOK] - k[K_PASSIVE]
        gradient[1] = k[K_PASSIVE]
    elif law == GROUNDHOOK_LAW:
        gradient[0] = -k[K_PASSIVE]
        gradient[1] = k[K_GROUNDHOOK] + k[K_PASSIVE]
    else:
        for index in range(4):
            gradient[index] = -k[K_GAINS + index]
    return float(
        gradient[0] * body_velocity_mps
        + gradient[1] * wheel_velocity_mps
        + gradient[2] * suspension_travel_m
        + gradient[3] * tire_deflection_m
    )


@kernel
def corrected_command(
    force_limit_n: float,
    law_force_n: float,
    drive: float,
    gradient: FloatArray,
    state_change: FloatArray,
    relative_velocity_mps: float,
) -> float:
    """The command for a state ``state_change`` (``[x_b', x_w', x_b - x_w, x_w - x_g]``) on from
    the one the controller computed it from (:func:`command_law`): the law's force moved along
    its gradient, held to the force limit, and when braking put through the semi-active gate (a
    force against the relative velocity), as the controller does; a held command (no gradient)
    as it is."""
    force = law_force_n
    moved = False
    for index in range(4):
        if gradient[index] != 0.0:
            moved = True
            force += gradient[index] * state_change[index]
    if not moved:
        return float(law_force_n)
    force = max(-force_limit_n, min(force_limit_n, force))
    if drive == REGENERATE_CODE and force * relative_velocity_mps >= 0.0:
        return 0.0
    return float(force)


@kernel
def _spends(s: FloatArray, k: FloatArray, capacitor_voltage_v: float) -> bool:
    """Whether the energy-aware controller spends (motors) at this sample: it decides from the
    bus voltage at its first sample, then switches with hysteresis between its two thresholds."""
    if s[C_DECISION] == UNDECIDED:
        s[C_DECISION] = SPENDING if capacitor_voltage_v >= k[K_SPEND_ABOVE] else HARVESTING
    elif s[C_DECISION] == SPENDING and capacitor_voltage_v <= k[K_HARVEST_BELOW]:
        s[C_DECISION] = HARVESTING
    elif s[C_DECISION] == HARVESTING and capacitor_voltage_v >= k[K_SPEND_ABOVE]:
        s[C_DECISION] = SPENDING
    return bool(s[C_DECISION] == SPENDING)


def hold_steps(settings: ControllerSettings, exchange_period_s: float) -> int:
    """Exchange steps per controller sample: its rate rounded to a whole number of steps per
    sample, at least one (an exchange slower than the controller samples every step); every
    step for a rate of 0."""
    if settings.sample_rate_hz <= 0.0:
        return 1
    return max(1, round(1.0 / (settings.sample_rate_hz * exchange_period_s)))


def law_of(settings: ControllerSettings) -> ControlLaw | None:
    """The law a mode runs (``energy_aware``: the one it is set to), ``None`` for no law."""
    mode = ControllerMode(settings.mode)
    if mode == ControllerMode.ENERGY_AWARE:
        return ControlLaw(settings.energy_aware_law)
    return MODE_LAWS.get(mode)


def feedback_gains(settings: ControllerSettings, plant: QuarterCarParameters) -> np.ndarray | None:
    """The control law as state feedback ``F = -K x``, ``x = [x_b', x_w', x_b - x_w, x_w - x_g]``
    (the mode's law, or the energy-aware one's), or ``None`` for a mode with no law.
    """
    law = law_of(settings)
    passive = settings.passive_damping_n_s_per_m
    if law == ControlLaw.SKYHOOK:
        return np.array([settings.skyhook_damping_n_s_per_m + passive, -passive, 0.0, 0.0])
    if law == ControlLaw.GROUNDHOOK:
        return np.array([passive, -settings.groundhook_damping_n_s_per_m - passive, 0.0, 0.0])
    if law == ControlLaw.LQR:
        return lqr_gains(plant, settings).gains
    return None


def sampled_loop_radius(plant: QuarterCarParameters, gains: np.ndarray, period_s: float) -> float:
    """Spectral radius of the loop the exchange closes: the plant stepped exactly over a period
    with the law's force, computed from the state at the start of it, held (above 1: the
    sampled loop is unstable, whatever the law does in continuous time).
    """
    from suspension_regen.model.quarter_car import zero_order_hold

    a, b = design_matrices(plant)
    ad, bd = zero_order_hold(a, b, period_s)
    return float(np.max(np.abs(np.linalg.eigvals(ad - bd @ gains[np.newaxis, :]))))


def lowest_stable_rate_hz(
    plant: QuarterCarParameters, gains: np.ndarray, rate_hz: float, top_hz: float
) -> int | None:
    """The lowest sampling rate (to 1 %, rounded up to a whole hertz) between ``rate_hz``, at
    which the sampled loop is unstable, and ``top_hz`` that makes it stable; ``None`` where even
    ``top_hz`` does not."""
    if sampled_loop_radius(plant, gains, 1.0 / top_hz) > 1.0:
        return None
    low, high = rate_hz, top_hz
    while high - low > 0.01 * low:
        middle = 0.5 * (low + high)
        if sampled_loop_radius(plant, gains, 1.0 / middle) > 1.0:
            low = middle
        else:
            high = middle
    return math.ceil(high)


def largest_stable_gain(
    settings: ControllerSettings, plant: QuarterCarParameters, gain_field: str, rate_hz: float
) -> float:
    """The largest value of the law's gain ``gain_field`` (a field of ``settings``, the others
    held) whose loop sampled at ``rate_hz`` is stable, by bisection on its share of today's."""
    full = float(getattr(settings, gain_field))
    scale_low, scale_high = 0.0, 1.0
    for _ in range(40):
        middle = 0.5 * (scale_low + scale_high)
        changed: dict[str, Any] = {gain_field: middle * full}
        scaled = feedback_gains(dataclasses.replace(settings, **changed), plant)
        if scaled is not None and sampled_loop_radius(plant, scaled, 1.0 / rate_hz) > 1.0:
            scale_high = middle
        else:
            scale_low = middle
    return scale_low * full
