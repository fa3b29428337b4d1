"""Studies that run the runner: sweeps, comparisons, calibration, coverage, reports, the weld, and the
replay's command."""
