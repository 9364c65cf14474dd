"""Linear analysis of the string dynamics: modes, gains, the communication step, plots."""
