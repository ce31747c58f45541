"""EMG processing against analytic cases: sinusoids through the filters, a modulated noise
carrier whose envelope is known, MVC normalisation, delay, resampling and trial statistics."""

import numpy as np
import pandas as pd
import pytest

from brachium import emg
from brachium.errors import InputError

RATE = 1500.0                                         # Hz, seed 001's sampling rate


def table(*columns, rate=RATE, names=None):
    t = np.arange(len(columns[0])) / rate
    names = names or [f"ch{k}" for k in range(len(columns))]
    return pd.DataFrame(np.column_stack(columns), index=pd.Index(t, name="time"), columns=names)


def sine(hz, amplitude=1.0, seconds=2.0, ramp=0.0):
    """A sine, its amplitude raised and lowered over ``ramp`` s at the ends (raised cosine)."""
    t = np.arange(int(seconds * RATE)) / RATE
    rise = np.clip(np.minimum(t, t[-1] - t) / ramp, 0, 1) if ramp else np.ones_like(t)
    return amplitude * 0.5 * (1 - np.cos(np.pi * rise)) * np.sin(2 * np.pi * hz * t)


def rectified_mean(hz, amplitude):
    """Mean of the sampled |sine| over whole periods (15 samples a period at 100 Hz)."""
    return amplitude * np.mean(np.abs(sine(hz, seconds=0.6)))


def middle(frame: pd.DataFrame) -> np.ndarray:
    """Away from the filters' end transients."""
    return frame.to_numpy()[len(frame) // 4: -len(frame) // 4]


def test_band_pass_keeps_the_band_and_removes_what_is_outside():
    no_envelope = emg.EmgPipeline(band_hz=(20.0, 200.0), envelope_hz=None)
    inside = emg.envelope(table(sine(80.0)), no_envelope)
    below = emg.envelope(table(sine(3.0)), no_envelope)
    above = emg.envelope(table(sine(600.0)), no_envelope)
    assert middle(inside).max() == pytest.approx(1.0, abs=5e-3)     # |sin|, gain 1
    assert middle(below).max() < 2e-6 and middle(above).max() < 2e-6    # measured 1.8e-7, 2.6e-7


def test_linear_envelope_of_a_steady_sine_is_its_rectified_mean():
    out = emg.envelope(table(sine(100.0, amplitude=3.0)), "seed001")
    np.testing.assert_allclose(middle(out), rectified_mean(100.0, 3.0), rtol=2e-4)
    assert rectified_mean(100.0, 3.0) == pytest.approx(2 * 3.0 / np.pi, rel=5e-3)


def test_envelope_of_modulated_noise_follows_the_modulation_without_lag():
    rng = np.random.default_rng(4)
    t = np.arange(int(3.0 * RATE)) / RATE
    burst = np.exp(-0.5 * ((t - 1.5) / 0.15) ** 2)            # known activation, peak 1.5 s
    carrier = emg._zero_lag(rng.normal(size=len(t)), "highpass", 30.0, RATE, 4)
    out = emg.process_emg(table(0.2 + burst * carrier * 1e-3 / 0.2), pipeline="seed001")
    expected = burst / burst.max()
    peak = t[np.argmax(out["ch0"].to_numpy())]
    assert peak == pytest.approx(1.5, abs=0.02)                # zero lag
    keep = (t > 0.5) & (t < 2.5)
    assert np.sqrt(np.mean((out["ch0"].to_numpy()[keep] - expected[keep]) ** 2)) < 0.06


def test_mvc_normalisation_delay_and_resampling():
    trial = table(sine(100.0, 1.0), sine(100.0, 2.0), names=["BIC", "TRI"])
    mvc_trial = table(sine(100.0, 4.0, ramp=0.5), sine(100.0, 4.0, ramp=0.5),
                      names=["BIC", "TRI"])
    mvc = emg.mvc_values([mvc_trial], "seed001")
    assert mvc["BIC"] == pytest.approx(rectified_mean(100.0, 4.0), rel=3e-3)
    frames = np.linspace(0.6, 1.4, 9)
    out = emg.process_emg(trial, mvc=mvc, delay=0.05, times=frames)
    np.testing.assert_allclose(out["BIC"], 0.25, rtol=3e-3)
    np.testing.assert_allclose(out["TRI"], 0.5, rtol=3e-3)
    assert list(out.index) == pytest.approx(list(frames))
    step = table(np.r_[np.zeros(1500), np.ones(1500)] * sine(100.0, 1.0, 2.0))
    shifted = emg.process_emg(step, pipeline="seed001", delay=0.05)
    plain = emg.process_emg(step, pipeline="seed001")
    np.testing.assert_allclose(shifted.index - plain.index, 0.05)
    np.testing.assert_allclose(shifted.to_numpy(), plain.to_numpy())


def test_means_and_standard_deviations_over_trials():
    a = table(np.full(100, 0.2), rate=100.0, names=["BIC"])
    b = table(np.full(100, 0.4), rate=100.0, names=["BIC"])
    mean, std = emg.trial_statistics([a, b], np.linspace(0.0, 0.9, 10))
    np.testing.assert_allclose(mean["BIC"], 0.3)
    np.testing.assert_allclose(std["BIC"], np.std([0.2, 0.4], ddof=1))


def test_bad_input_names_what_is_wrong():
    irregular = table(sine(50.0))
    irregular.index = np.r_[irregular.index[:10], irregular.index[10:] + 0.01]
    with pytest.raises(InputError, match=r"sample 10 \(t = 0.0166"):
        emg.envelope(irregular)
    with pytest.raises(InputError, match="lowpass cut-off 900 Hz"):
        emg.envelope(table(sine(50.0)), emg.EmgPipeline(band_hz=(20.0, 900.0)))
    with pytest.raises(InputError, match=r"no MVC value for EMG channel\(s\) \['TRI'\]"):
        emg.process_emg(table(sine(50.0), sine(50.0), names=["BIC", "TRI"]), mvc={"BIC": 1.0})
    with pytest.raises(InputError, match="the EMG covers 0 to"):
        emg.process_emg(table(sine(50.0)), times=[0.0, 5.0])
    with pytest.raises(InputError, match="at least 2"):
        emg.trial_statistics([table(sine(50.0))], [0.1])


def test_command_line_processes_a_storage_file(tmp_path):
    from typer.testing import CliRunner

    from brachium.cli.main import app
    from brachium.io import read_storage, write_storage

    write_storage(table(sine(100.0, 1.0), names=["BIC"]), tmp_path / "raw.sto", name="emg")
    write_storage(table(sine(100.0, 2.0, ramp=0.5), names=["BIC"]), tmp_path / "mvc.sto",
                  name="emg")
    motion = pd.DataFrame({"r_elbow_flex": np.zeros(5)},
                          index=pd.Index(np.linspace(0.8, 1.2, 5), name="time"))
    write_storage(motion, tmp_path / "ik.mot", name="Coordinates")
    done = CliRunner().invoke(app, ["emg", "process", str(tmp_path / "raw.sto"), "--mvc",
                                    str(tmp_path / "mvc.sto"), "--motion", str(tmp_path / "ik.mot"),
                                    "--output", str(tmp_path / "emg.sto")])
    assert done.exit_code == 0, done.output
    out = read_storage(tmp_path / "emg.sto")
    np.testing.assert_allclose(out["BIC"], 0.5, rtol=5e-3)
    bad = CliRunner().invoke(app, ["emg", "process", str(tmp_path / "raw.sto"), "--channels",
                                   "TRI"])
    assert bad.exit_code == 2 and "no channel(s) ['TRI']" in bad.output
