"""Validation at every door: one module per kind of input, used by the API and the CLI alike.

Each check either returns the input in the form the computation needs (SI units, frames first)
or raises :class:`~brachium.errors.InputError` naming the culprit: the file and line, the column,
the frame and its time, the muscle, the option. Nothing is clamped, filled or extrapolated
silently; what is changed on purpose (a motion resampled onto uniform time) is said in a
:class:`~brachium.errors.BrachiumWarning`.

=================  ====================================================================
``sampling``       time columns: finite, increasing, uniform or not, spans that cover
``tables``         DataFrames where DataFrames are expected; numeric, finite, non-empty
``units``          a coordinate's value as the field writes it (rad and °, m)
``postures``       (N, C) postures: shape, finite, within the coordinates' ranges
``motion``         motion tables → model coordinates: names, degrees vs radians, ranges
``markers``        marker tables for inverse kinematics
``emg``            raw and normalised EMG: finite, 0..1, covering the motion
``excitations``    excitation tables and functions: 0..1, covering the simulated span
``filters``        low-pass cut-offs: positive, below the Nyquist frequency
``paths``          input files and output files or folders, checked before any work
=================  ====================================================================
"""
