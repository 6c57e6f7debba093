"""Co-simulation of the hydraulic servo (HydraulicServo.fmu) and its integral
sliding-mode controller (IntegralSMC.fmu): the paper's scenarios through
fmpy, metrics, figures, the summary, and an SSP archive of the loop.

    python -m cosim run [--scenario NAME ...] [--jobs N] [--out results/]
    python -m cosim ssp [--scenario NAME] [--out results/]
"""
