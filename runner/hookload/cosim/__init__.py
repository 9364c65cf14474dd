"""Co-simulation: the master that steps the FMUs, runs of scenarios in processes and sweeps on Dask,
and the exports of a scenario (SSP, container FMU, the coupling a C host reads)."""
