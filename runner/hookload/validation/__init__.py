"""Validation against the laboratory (Glomstad 2012): the observations and numeric targets measured
on the 18 test scenarios and the field case, the report, and the refit of the calibrated values."""
