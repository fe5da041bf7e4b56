"""ISO 8608 table, PSD estimation and grade classification."""

from pathlib import Path

import numpy as np
import pytest

from suspension_regen.model import iso8608

SHARED_TABLE = Path(__file__).resolve().parents[3] / "shared" / "data" / "iso8608_grades.csv"


def test_grades_follow_table_1():
    assert list(iso8608.GRADES) == list("ABCDEFGH")
    assert iso8608.grade("A").nominal_m3 == pytest.approx(16e-6)
    assert iso8608.grade("H").upper_m3 == pytest.approx(524288e-6)
    for grade in iso8608.GRADES.values():
        assert grade.lower_m3 < grade.nominal_m3 < grade.upper_m3
        assert grade.nominal_m3 == pytest.approx(np.sqrt(grade.lower_m3 * grade.upper_m3))


@pytest.mark.skipif(not SHARED_TABLE.exists(), reason="shared/ not beside the checkout")
def test_shipped_table_is_the_papers():
    shipped = Path(iso8608.__file__).resolve().parents[1] / "data" / "iso8608_grades.csv"
    assert shipped.read_text() == SHARED_TABLE.read_text()


def test_unknown_grade_is_refused_with_the_allowed_letters():
    with pytest.raises(ValueError, match=r"'Z'.*A, B, C, D, E, F, G, H"):
        iso8608.grade("Z")


@pytest.mark.parametrize("letter", list("ABCDEFGH"))
def test_classify_nominal_and_bounds(letter):
    grade = iso8608.grade(letter)
    assert iso8608.classify(grade.nominal_m3) == letter
    assert iso8608.classify(grade.lower_m3 * 1.01) == letter
    assert iso8608.classify(grade.upper_m3 * 0.99) == letter


def test_estimate_recovers_an_exact_power_law_profile():
    """A profile synthesised from the ISO PSD by random-phase harmonics is estimated back."""
    rng = np.random.default_rng(3)
    spacing, count = 0.05, 2**18
    n = np.fft.rfftfreq(count, spacing)[1:]
    roughness = iso8608.grade("D").nominal_m3
    amplitude = np.sqrt(2.0 * iso8608.spatial_psd_m3(n, roughness) * (n[1] - n[0]))
    phases = rng.uniform(0.0, 2.0 * np.pi, n.size)
    spectrum = np.concatenate([[0.0], amplitude * np.exp(1j * phases)]) * count / 2.0
    heights = np.fft.irfft(spectrum, count)
    estimate = iso8608.estimate_roughness_m3(heights, spacing)
    assert estimate == pytest.approx(roughness, rel=0.1)
    assert iso8608.classify(estimate) == "D"


def test_estimate_refuses_a_profile_too_short():
    with pytest.raises(ValueError, match="cannot resolve"):
        iso8608.estimate_roughness_m3(np.zeros(500), 0.1)
