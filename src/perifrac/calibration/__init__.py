"""Calibrations of the discrete model on canonical problems, run once and shipped as tables.

- :mod:`~perifrac.calibration.kfield`: the K-field problem behind the toughness factor of
  ``critical_stretch.source: calibrated`` (:mod:`perifrac.material.toughness`).
"""
