"""Co-simulation of the hydraulic servo (HydraulicServo.fmu) and its integral
sliding-mode controller (IntegralSMC.fmu): the paper's scenarios through
fmpy, metrics, figures, the summary, an SSP archive of the loop, and
robustness sweeps on Dask through the native master `cosim-loop`.

    python -m cosim run [--scenario NAME ...] [--set COMPONENT.NAME=VALUE ...] [--jobs N] [--out results/]
    python -m cosim sweep SCENARIO --vary COMPONENT.NAME=LO:HI ... --samples N [--seed S] [--grid]
                          [--scheduler ADDRESS] --out DIR
    python -m cosim ssp [--scenario NAME] [--out results/]
"""
