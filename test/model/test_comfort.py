"""ISO 2631-1 frequency weighting: the analogue W_k against the standard's table, its digital form
at a run's rate, and the weighted RMS of a stream."""

import math

import numpy as np
import pytest

from suspension_regen.model.comfort import (
    WeightedRms,
    analog_filter,
    analog_gain,
    digital_filter,
    digital_gain,
    filter_sections,
)

W_K_TABLE = {
    0.5: 0.418,
    0.63: 0.459,
    0.8: 0.477,
    1.0: 0.482,
    1.25: 0.484,
    1.6: 0.494,
    2.0: 0.531,
    2.5: 0.631,
    3.15: 0.804,
    4.0: 0.967,
    5.0: 1.039,
    6.3: 1.054,
    8.0: 1.036,
    10.0: 0.988,
    12.5: 0.902,
    16.0: 0.768,
    20.0: 0.636,
    25.0: 0.513,
    31.5: 0.405,
    40.0: 0.314,
    50.0: 0.246,
    63.0: 0.186,
    80.0: 0.132,
}
"""ISO 2631-1 (1997) Table 3, W_k, at the one-third-octave centre frequencies (factor, not per
mille)."""


W_D_TABLE = {
    0.5: 0.853,
    0.63: 0.944,
    0.8: 0.992,
    1.0: 1.011,
    1.25: 1.008,
    1.6: 0.968,
    2.0: 0.890,
    2.5: 0.776,
    3.15: 0.642,
    4.0: 0.512,
    5.0: 0.409,
    6.3: 0.323,
    8.0: 0.253,
    12.5: 0.161,
    16.0: 0.125,
    20.0: 0.100,
}
"""ISO 2631-1 (1997) Table 3, W_d, 0.5 to 20 Hz (10 Hz left out: the value at hand for it is
not certain)."""


def test_w_d_has_the_standards_tabulated_gains():
    frequency = np.array(list(W_D_TABLE))
    assert analog_gain("W_d", frequency) == pytest.approx(list(W_D_TABLE.values()), rel=0.005)


def test_w_k_has_the_standards_tabulated_gains():
    frequency = np.array(list(W_K_TABLE))
    assert analog_gain("W_k", frequency) == pytest.approx(list(W_K_TABLE.values()), rel=0.005)


def test_the_digital_w_k_at_1_khz_follows_the_analogue_one():
    frequency = np.array([f for f in W_K_TABLE if f <= 63.0])
    assert digital_gain("W_k", 1000.0, frequency) == pytest.approx(
        analog_gain("W_k", frequency), rel=0.02
    )


def test_w_e_is_w_ds_transition_an_octave_lower():
    """W_e has W_d's acceleration-velocity transition at half its frequency (the standard's
    Table A.2; its own table is not at hand): apart from the shared band limit, W_e at f is W_d
    at 2 f."""
    frequency = np.array([1.6, 2.5, 4.0, 6.3, 10.0])
    ratio = analog_gain("W_e", frequency) / analog_gain("W_d", 2.0 * frequency)
    assert ratio == pytest.approx(np.ones(len(frequency)), rel=0.005)


REFERENCE_GAINS = {"W_d": 0.1261, "W_e": 0.06287}
"""ISO 8041's value of each weighting at its reference frequency, 100 rad/s (15.915 Hz), as an
instrument maker quotes them (zetlab.com, frequency weighting functions): the one tabulated value
of W_e at hand."""


@pytest.mark.parametrize("name", list(REFERENCE_GAINS))
def test_the_rotational_w_e_has_the_standards_gain_at_its_reference_frequency(name):
    frequency_hz = 100.0 / (2.0 * math.pi)
    assert float(analog_gain(name, frequency_hz)) == pytest.approx(REFERENCE_GAINS[name], rel=0.001)


def test_a_sine_is_weighted_by_its_gain_and_a_stream_equals_the_record():
    rate_hz, frequency_hz = 1000.0, 5.0
    time_s = np.arange(int(20 * rate_hz)) / rate_hz
    sine = np.sin(2 * math.pi * frequency_hz * time_s)
    whole = WeightedRms("W_k", rate_hz)
    whole.add_array(sine)
    streamed = WeightedRms("W_k", rate_hz)
    for block in np.array_split(sine, 37):
        streamed.add_array(block)
    assert streamed.rms == pytest.approx(whole.rms, rel=1e-12)
    expected = W_K_TABLE[frequency_hz] / math.sqrt(2.0)
    assert whole.rms == pytest.approx(expected, rel=0.02)
    assert math.isnan(WeightedRms("W_k", rate_hz).rms)


@pytest.mark.parametrize("name", ["W_k", "W_d", "W_e"])
@pytest.mark.parametrize("rate_hz", [1000.0, 8000.0])
def test_the_sections_are_scipys_bilinear_design_factor_by_factor(name, rate_hz):
    """Each analogue factor transformed on its own gives the transfer function that scipy's
    ``bilinear_zpk`` of the whole filter gives (the run no longer imports ``scipy.signal``): to
    9e-8 at most, at 0.05 Hz at 8 kHz, where the poles crowd z = 1 and each design rounds its own
    way."""
    from scipy import signal

    numerator, denominator = analog_filter(name)
    zeros, poles, gain = signal.bilinear_zpk(*signal.tf2zpk(numerator, denominator), rate_hz)
    frequency = np.geomspace(0.05, 0.45 * rate_hz, 400)
    _, theirs = signal.sosfreqz(signal.zpk2sos(zeros, poles, gain), worN=frequency, fs=rate_hz)
    assert digital_gain(name, rate_hz, frequency) == pytest.approx(np.abs(theirs), rel=1e-6)


def test_the_compiled_filter_is_scipys_sosfilt_carried_over_blocks():
    from scipy import signal

    sections = digital_filter("W_k", 1000.0)
    values = np.random.default_rng(5).normal(size=5000)
    expected, _ = signal.sosfilt(sections, values, zi=np.zeros((sections.shape[0], 2)))
    state = np.zeros((sections.shape[0], 2))
    got = np.concatenate(
        [filter_sections(sections, block, state) for block in np.array_split(values, 7)]
    )
    assert got == pytest.approx(expected, rel=1e-12, abs=1e-15)
