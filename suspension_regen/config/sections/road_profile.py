"""The road under the wheel: profile, grade, speed and events."""

from __future__ import annotations

from suspension_regen.config.parameter import ParameterSpec
from suspension_regen.model.iso8608 import GRADES
from suspension_regen.model.kinds import (
    CORNERS,
    TRACK_WIDTH_RANGE_M,
    WHEELBASE_RANGE_M,
    RoadProfile,
)

GRADE_CHOICES = tuple(GRADES)

SECTION: tuple[ParameterSpec, ...] = (
    ParameterSpec(
        "road_profile.profile",
        RoadProfile.ISO8608.value,
        "",
        "Road excitation; `recorded` replays the road of `road_profile.recorded_bag`.",
        choices=tuple(RoadProfile),
    ),
    ParameterSpec(
        "road_profile.recorded_bag",
        "",
        "",
        "Bag (directory or .mcap) whose road/profile a `recorded` road replays; recorded at"
        " sim.rate_hz, at least as long as the run.",
    ),
    ParameterSpec(
        "road_profile.grade",
        "B",
        "",
        "ISO 8608 grade of an `iso8608` road (nominal Gq(n0), Table 1).",
        choices=GRADE_CHOICES,
    ),
    ParameterSpec(
        "road_profile.speed_kmh",
        40.0,
        "km/h",
        "Vehicle speed on `iso8608`, `bump` and `pothole` roads (distance only on `sine`,"
        " `sweep`).",
        0.1,
        250.0,
    ),
    ParameterSpec(
        "road_profile.seed",
        1,
        "",
        "Seed of the random road; the same seed gives the same road.",
        0,
        2**63 - 1,
    ),
    ParameterSpec(
        "road_profile.cutoff_spatial_frequency_per_m",
        0.011,
        "1/m",
        "Low cut-off n_c of the filtered white noise (f0 = n_c v); the road's height variance"
        " grows as 1 / n_c, so it stays above 1/1000 m (waves up to a kilometre long).",
        0.001,
        0.05,
    ),
    ParameterSpec(
        "road_profile.contact_length_m",
        0.15,
        "m",
        "Length of the tyre's contact patch, over which it averages a random road (its upper"
        " band limit: waves shorter than this barely reach the wheel); 0: a point follower.",
        0.0,
        1.0,
    ),
    ParameterSpec(
        "road_profile.wheel",
        "",
        "",
        "The wheel of a car whose track an `iso8608` road is (a two-track road: left and right"
        " tracks with the isotropic coherence, the rear wheels a wheelbase behind); empty: the"
        " single corner's own road. `run --vehicle` and `simulate --vehicle` set it.",
        choices=("", *CORNERS),
    ),
    ParameterSpec(
        "road_profile.wheelbase_m",
        2.7,
        "m",
        "Distance from the front wheels to the rear ones on a two-track road.",
        WHEELBASE_RANGE_M[0],
        WHEELBASE_RANGE_M[1],
    ),
    ParameterSpec(
        "road_profile.track_width_m",
        1.5,
        "m",
        "Distance between the left and right tracks of a two-track road.",
        TRACK_WIDTH_RANGE_M[0],
        TRACK_WIDTH_RANGE_M[1],
    ),
    ParameterSpec(
        "road_profile.sine_frequency_hz",
        1.49,
        "Hz",
        "Frequency of a `sine` road; below half of `sim.rate_hz`.",
        0.01,
        1000.0,
    ),
    ParameterSpec(
        "road_profile.sine_amplitude_m",
        0.01,
        "m",
        "Amplitude of `sine` and `sweep` roads.",
        0.0,
        0.5,
    ),
    ParameterSpec(
        "road_profile.sweep_start_frequency_hz",
        0.5,
        "Hz",
        "Start frequency of a linear `sweep` spanning `sim.duration_s`.",
        0.01,
        1000.0,
    ),
    ParameterSpec(
        "road_profile.sweep_end_frequency_hz",
        25.0,
        "Hz",
        "End frequency of a `sweep`; below half of `sim.rate_hz`.",
        0.01,
        1000.0,
    ),
    ParameterSpec(
        "road_profile.event_height_m",
        0.05,
        "m",
        "Height of a `bump`, depth of a `pothole` (raised-cosine shape).",
        0.0,
        0.3,
        minimum_exclusive=True,
    ),
    ParameterSpec(
        "road_profile.event_length_m",
        0.5,
        "m",
        "Length of the bump or pothole along the road.",
        0.01,
        20.0,
    ),
    ParameterSpec(
        "road_profile.event_position_m",
        10.0,
        "m",
        "Distance from the start at which the event begins.",
        0.0,
        1.0e5,
    ),
    ParameterSpec(
        "road_profile.segment_grades",
        ["B", "C", "D"],
        "",
        "ISO 8608 grade of each segment of a `variable` road; the last segment extends to the end.",
        choices=GRADE_CHOICES,
    ),
    ParameterSpec(
        "road_profile.segment_lengths_m",
        [200.0, 200.0, 200.0],
        "m",
        "Length of each segment of a `variable` road.",
        0.0,
        1.0e6,
        minimum_exclusive=True,
    ),
    ParameterSpec(
        "road_profile.segment_speeds_kmh",
        [40.0, 60.0, 30.0],
        "km/h",
        "Speed on each segment of a `variable` road.",
        0.0,
        250.0,
        minimum_exclusive=True,
    ),
)
